// Messages always in sight: the status bar along the window's bottom edge (run state, time,
// landmark, saturation, link, the last refusal or error), transient notifications over the
// task view, and the Log window with every message of the session (View > Log, key L).
#include <GLFW/glfw3.h>  // key codes (Dear ImGui 1.86 indexes KeysDown by them)
#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "panel.hpp"
#include "widgets.hpp"

namespace panservo::gui {

namespace {

constexpr int kToastsShown = 4;

ImVec4 level_colour(Level l) {
  switch (l) {
    case Level::error:
      return {1.0f, 0.42f, 0.35f, 1};
    case Level::warning:
      return {1.0f, 0.72f, 0.25f, 1};
    case Level::done:
      return {0.45f, 0.88f, 0.5f, 1};
    default:
      return {0.85f, 0.87f, 0.90f, 1};
  }
}

class StatusPanel : public Panel {
 public:
  void keys(PanelContext&) override {
    if (shortcut(GLFW_KEY_L)) log_open_ = !log_open_;
  }
  void draw(PanelContext& c) override;     // the status bar
  void overlay(PanelContext& c) override;  // the Log window and the notifications

 private:
  void log_window(PanelContext& c);
  static void notifications(PanelContext& c);
  bool log_open_ = false;
};

PANSERVO_PANEL(StatusPanel, "status", Slot::window, 20, nullptr, false);

void StatusPanel::draw(PanelContext& c) {
  const ImGuiIO& io = ImGui::GetIO();
  const SessionState& now = c.now;
  const LaneState& st = now.lanes[0].state;
  const float h = c.status_h;
  ImGui::SetNextWindowPos({0, io.DisplaySize.y - h}, ImGuiCond_Always);
  ImGui::SetNextWindowSize({io.DisplaySize.x, h}, ImGuiCond_Always);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, {8, 2});
  ImGui::PushStyleVar(ImGuiStyleVar_WindowRounding, 0);
  ImGui::Begin("##status", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing |
                   ImGuiWindowFlags_NoBringToFrontOnFocus);
  ImGui::AlignTextToFramePadding();
  const Sample& cur = st.current;
  if (now.paused)
    ImGui::TextColored({0.95f, 0.85f, 0.3f, 1}, "PAUSED");
  else if (st.ended)
    ImGui::TextColored({0.95f, 0.85f, 0.3f, 1}, "ENDED");
  else
    ImGui::TextColored({0.4f, 0.85f, 0.4f, 1}, "RUNNING");
  ImGui::SameLine();
  if (now.no_robot())
    ImGui::Text("t = %.2f s (the robot's last sample)", now.drawn_time(0));
  else
    ImGui::Text("t = %.2f s", cur.t);
  ImGui::SameLine();
  if (now.no_robot())
    ImGui::TextColored(level_colour(Level::error), "NO ROBOT: link %s",
                       now.link.port_open ? "silent" : "port not open, retrying");
  else if (cur.out.status == Status::ok)
    ImGui::TextColored({0.4f, 0.85f, 0.4f, 1}, "landmark visible");
  else if (now.waiting_for_first_frame(0))
    ImGui::TextColored(level_colour(Level::warning), "waiting for the first frame");
  else
    ImGui::TextColored(level_colour(Level::error), "LANDMARK LOST (%s)", to_string(cur.out.status));
  if (!st.saturated.empty()) {
    ImGui::SameLine();
    ImGui::TextColored(level_colour(Level::warning), "saturates: %s", st.saturated.c_str());
  }
  ImGui::SameLine();
  if (ImGui::SmallButton(log_open_ ? "hide log (L)" : "log (L)")) log_open_ = !log_open_;
  item_trace().item("button", "log");
  if (const std::string& message = c.log.message(); !message.empty()) {
    ImGui::SameLine();
    if (ImGui::SmallButton("x")) c.log.dismiss();
    ImGui::SameLine();
    // One line: the first of the message; the whole of it is in the log and its tooltip.
    const std::string first = message.substr(0, message.find('\n'));
    ImGui::TextColored(level_colour(Level::error), "%s", first.c_str());
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", message.c_str());
  }
  ImGui::End();
  ImGui::PopStyleVar(2);
}

void StatusPanel::overlay(PanelContext& c) {
  log_window(c);
  notifications(c);
}

void StatusPanel::notifications(PanelContext& c) {
  // The newest warnings and errors of the last seconds, stacked up from the bottom right of the
  // task views (their titles and legends are at the top).
  const double now = ImGui::GetTime();
  int shown = 0;
  const ImGuiIO& io = ImGui::GetIO();
  const Columns& cols = c.cols;
  const float right = io.DisplaySize.x - cols.right - 12;
  float y = io.DisplaySize.y - c.status_h - 40;
  // Within the task views' column, whatever the window's width.
  const float wide = std::clamp(io.DisplaySize.x - cols.left - cols.right - 24, 120.0f, 420.0f);
  const std::vector<LogLine>& log = c.log.lines();
  for (auto it = log.rbegin(); it != log.rend() && shown < kToastsShown; ++it) {
    if (now - it->wall > MessageLog::kShownSeconds) break;
    if (it->level == Level::info) continue;
    const std::string id = "##toast" + std::to_string(shown);
    ImGui::SetNextWindowPos({right, y}, ImGuiCond_Always, {1, 1});
    ImGui::SetNextWindowBgAlpha(0.88f);
    ImGui::SetNextWindowSizeConstraints({120, 0}, {wide, 200});
    ImGui::Begin(id.c_str(), nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                     ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing |
                     ImGuiWindowFlags_NoInputs | ImGuiWindowFlags_NoNav);
    ImGui::PushTextWrapPos(wide - 20);
    ImGui::TextColored(level_colour(it->level), "%s", it->text.c_str());
    if (it->count > 1) {
      ImGui::SameLine();
      ImGui::TextDisabled("(x%d)", it->count);
    }
    ImGui::PopTextWrapPos();
    y -= ImGui::GetWindowHeight() + 6;
    ImGui::End();
    ++shown;
  }
}

void StatusPanel::log_window(PanelContext& c) {
  if (!log_open_) return;
  const ImGuiIO& io = ImGui::GetIO();
  const std::vector<LogLine>& log = c.log.lines();
  ImGui::SetNextWindowPos({c.cols.left + 20, io.DisplaySize.y * 0.45f}, ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize({620, 260}, ImGuiCond_FirstUseEver);
  if (!ImGui::Begin("Log", &log_open_)) {
    ImGui::End();
    return;
  }
  item_trace().window("Log");
  if (ImGui::SmallButton("copy all")) {
    std::string all;
    for (const LogLine& l : log) all += MessageLog::format(l) + "\n";
    ImGui::SetClipboardText(all.c_str());
  }
  ImGui::SameLine();
  ImGui::Text("%zu messages this session", log.size());
  ImGui::Separator();
  ImGui::BeginChild("lines");
  for (const LogLine& l : log)
    ImGui::TextColored(level_colour(l.level), "%s", MessageLog::format(l).c_str());
  if (ImGui::GetScrollY() >= ImGui::GetScrollMaxY() - 4) ImGui::SetScrollHereY(1.0f);
  ImGui::EndChild();
  ImGui::End();
}

}  // namespace

}  // namespace panservo::gui
