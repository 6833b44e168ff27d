// Messages always in sight: the status bar along the window's bottom edge (run state, time,
// landmark, saturation, link, the last refusal or error), transient notifications over the
// task view, and the Log window with every message of the session (View > Log, key L).
#include <GLFW/glfw3.h>  // key codes (Dear ImGui 1.86 indexes KeysDown by them)
#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "../gui_app.hpp"
#include "panservo/core/capabilities.hpp"
#include "widgets.hpp"

namespace panservo::gui {

namespace {

constexpr double kToastSeconds = 6.0;  // how long a notification stays up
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

const char* level_name(Level l) {
  return l == Level::error     ? "error"
         : l == Level::warning ? "warning"
         : l == Level::done    ? "done"
                               : "info";
}

}  // namespace

void GuiApp::notify(Level level, const std::string& text) {
  const double wall = ImGui::GetCurrentContext() ? ImGui::GetTime() : 0.0;
  // The same message again while the last one is still shown: one line with a count.
  if (!log_.empty() && log_.back().level == level && log_.back().text == text &&
      wall - log_.back().wall < kToastSeconds) {
    ++log_.back().count;
    log_.back().wall = wall;
    return;
  }
  LogLine line;
  line.wall = wall;
  line.sim_t = lanes_.empty() ? 0.0 : lanes_[0].state.current.t;
  line.level = level;
  line.text = text;
  // Also on standard output, where scripted runs and tests read it.
  std::printf("gui: %s: %s\n", level_name(level), text.c_str());
  std::fflush(stdout);
  log_.push_back(std::move(line));
}

float GuiApp::status_height() const {
  return ImGui::GetFrameHeight() + 4;
}

void GuiApp::status_bar() {
  const ImGuiIO& io = ImGui::GetIO();
  if (!typing_text() && ImGui::IsKeyPressed(GLFW_KEY_L, false)) log_open_ = !log_open_;
  const float h = status_height();
  ImGui::SetNextWindowPos({0, io.DisplaySize.y - h}, ImGuiCond_Always);
  ImGui::SetNextWindowSize({io.DisplaySize.x, h}, ImGuiCond_Always);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, {8, 2});
  ImGui::PushStyleVar(ImGuiStyleVar_WindowRounding, 0);
  ImGui::Begin("##status", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing |
                   ImGuiWindowFlags_NoBringToFrontOnFocus);
  ImGui::AlignTextToFramePadding();
  const Sample& c = lanes_[0].state.current;
  const bool no_robot = link_ && !link_stats_.link_up;
  if (sim_->paused)
    ImGui::TextColored({0.95f, 0.85f, 0.3f, 1}, "PAUSED");
  else if (lanes_[0].state.ended)
    ImGui::TextColored({0.95f, 0.85f, 0.3f, 1}, "ENDED");
  else
    ImGui::TextColored({0.4f, 0.85f, 0.4f, 1}, "RUNNING");
  ImGui::SameLine();
  ImGui::Text("t = %.2f s", c.t);
  ImGui::SameLine();
  if (no_robot)
    ImGui::TextColored(level_colour(Level::error), "NO ROBOT: link %s",
                       link_stats_.port_open ? "silent" : "port not open, retrying");
  else if (c.out.status == Status::ok)
    ImGui::TextColored({0.4f, 0.85f, 0.4f, 1}, "landmark visible");
  else if (waiting_for_first_frame(0))
    ImGui::TextColored(level_colour(Level::warning), "waiting for the first frame");
  else
    ImGui::TextColored(level_colour(Level::error), "LANDMARK LOST (%s)", to_string(c.out.status));
  if (!lanes_[0].state.saturated.empty()) {
    ImGui::SameLine();
    ImGui::TextColored(level_colour(Level::warning), "saturates: %s",
                       lanes_[0].state.saturated.c_str());
  }
  ImGui::SameLine();
  if (ImGui::SmallButton(log_open_ ? "hide log (L)" : "log (L)")) log_open_ = !log_open_;
  item_trace().item("button", "log");
  if (!message_.empty()) {
    ImGui::SameLine();
    if (ImGui::SmallButton("x")) message_.clear();
    ImGui::SameLine();
    // One line: the first of the message; the whole of it is in the log and its tooltip.
    const std::string first = message_.substr(0, message_.find('\n'));
    ImGui::TextColored(level_colour(Level::error), "%s", first.c_str());
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", message_.c_str());
  }
  ImGui::End();
  ImGui::PopStyleVar(2);
}

void GuiApp::notifications() {
  // The newest warnings and errors of the last seconds, stacked up from the bottom right of the
  // task views (their titles and legends are at the top).
  const double now = ImGui::GetTime();
  int shown = 0;
  const ImGuiIO& io = ImGui::GetIO();
  const float right = io.DisplaySize.x - cols_.right - 12;
  float y = io.DisplaySize.y - status_height() - 40;
  // Within the task views' column, whatever the window's width.
  const float wide = std::clamp(io.DisplaySize.x - cols_.left - cols_.right - 24, 120.0f, 420.0f);
  for (auto it = log_.rbegin(); it != log_.rend() && shown < kToastsShown; ++it) {
    if (now - it->wall > kToastSeconds) break;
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

void GuiApp::log_window() {
  if (!log_open_) return;
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos({cols_.left + 20, io.DisplaySize.y * 0.45f}, ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize({620, 260}, ImGuiCond_FirstUseEver);
  if (!ImGui::Begin("Log", &log_open_)) {
    ImGui::End();
    return;
  }
  item_trace().window("Log");
  if (ImGui::SmallButton("copy all")) {
    std::string all;
    for (const LogLine& l : log_) all += format_log_line(l) + "\n";
    ImGui::SetClipboardText(all.c_str());
  }
  ImGui::SameLine();
  ImGui::Text("%zu messages this session", log_.size());
  ImGui::Separator();
  ImGui::BeginChild("lines");
  for (const LogLine& l : log_)
    ImGui::TextColored(level_colour(l.level), "%s", format_log_line(l).c_str());
  if (ImGui::GetScrollY() >= ImGui::GetScrollMaxY() - 4) ImGui::SetScrollHereY(1.0f);
  ImGui::EndChild();
  ImGui::End();
}

std::string GuiApp::format_log_line(const LogLine& l) {
  char head[64];
  std::snprintf(head, sizeof head, "[%7.2f s, sim %6.2f s] %-7s ", l.wall, l.sim_t,
                level_name(l.level));
  return head + l.text + (l.count > 1 ? " (x" + std::to_string(l.count) + ")" : "");
}

}  // namespace panservo::gui
