// The main menu bar, its shortcuts and the Open and Save scene popups.
#include <GLFW/glfw3.h>  // key codes (Dear ImGui 1.86 indexes KeysDown by them)
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "panel.hpp"
#include "panservo/scene/locate.hpp"
#include "widgets.hpp"

namespace panservo::gui {

namespace {

// The scenes that come with panservo (installed, or assets/scenes in the build tree), sorted:
// the scenario list of File.
const std::vector<std::string>& bundled_list() {
  static const std::vector<std::string> list = bundled_scenes();
  return list;
}

// Where Save proposes to write: the scene's own file, unless it is a bundled one (installed
// with panservo, or the source tree's assets/): then a file of its name in the working folder.
std::string default_save_path(const std::string& scene_path) {
  if (scene_path.empty()) return "scene.toml";
  const std::filesystem::path p(scene_path);
  std::error_code ec;
  for (const std::string& b : bundled_list())
    if (std::filesystem::equivalent(p, b, ec)) return p.filename().string();
  return scene_path;
}

// A file dialog's path field, selected when the dialog opens (typing replaces it); true on
// Enter.
bool path_field(std::string* path) {
  ImGui::SetNextItemWidth(420);
  if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
  return ImGui::InputText("file", path,
                          ImGuiInputTextFlags_EnterReturnsTrue | ImGuiInputTextFlags_AutoSelectAll);
}

// The dialog's action and Cancel buttons, each closing it; true when the action is chosen (or
// `enter` was pressed in its field).
bool action_or_cancel(const char* action, bool enter) {
  const bool act = ImGui::Button(action) || enter;
  ImGui::SameLine();
  const bool cancel = ImGui::Button("Cancel");
  if (act || cancel) ImGui::CloseCurrentPopup();
  return act;
}

class MenuPanel : public Panel {
 public:
  void keys(PanelContext& c) override;
  void draw(PanelContext& c) override;
  void overlay(PanelContext& c) override;  // the Open and Save popups

 private:
  void ask_save(const SessionState& now) {  // the Save dialog, on the scene's own file
    save_path_ = default_save_path(now.scene_path);
    save_popup_ = true;
  }
  std::string open_path_, save_path_;
  bool open_popup_ = false, save_popup_ = false;
};

PANSERVO_PANEL(MenuPanel, "menu", Slot::window, 10, nullptr, false);

void MenuPanel::keys(PanelContext& c) {
  if (ImGui::IsKeyPressed(GLFW_KEY_F12, false)) c.send(ask::Screenshot{});
  const bool ctrl = ImGui::GetIO().KeyCtrl;
  if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_O, false)) open_popup_ = true;
  if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_S, false)) ask_save(c.now);
  if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_Q, false)) c.send(ask::Quit{});
}

void MenuPanel::draw(PanelContext& c) {
  const SessionState& now = c.now;
  Settings& settings = c.settings;
  if (!ImGui::BeginMainMenuBar()) return;
  const bool file = ImGui::BeginMenu("File");
  item_trace().item("menu", "File");
  if (file) {
    if (ImGui::MenuItem("Open scene...", "Ctrl+O")) open_popup_ = true;
    const bool bundled = ImGui::BeginMenu("Bundled scenes", !bundled_list().empty());
    item_trace().item("menu", "Bundled scenes");
    if (bundled) {
      for (const std::string& b : bundled_list()) {
        const std::string name = std::filesystem::path(b).stem().string();
        if (ImGui::MenuItem(name.c_str())) c.send(ask::Open{b});
        item_trace().item("scene", name);
      }
      ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Open recent", !settings.recent.empty())) {
      for (const std::string& r : std::vector<std::string>(settings.recent))
        if (ImGui::MenuItem(r.c_str())) c.send(ask::Open{r});
      ImGui::EndMenu();
    }
    if (ImGui::MenuItem("Save scene as...", "Ctrl+S")) ask_save(now);
    ImGui::Separator();
    if (ImGui::MenuItem("Screenshot", "F12")) c.send(ask::Screenshot{});
    if (ImGui::MenuItem("Record video frames", nullptr, now.recording))
      c.send(ask::RecordVideo{!now.recording});
    if (ImGui::MenuItem("Record the trace (CSV)", nullptr, now.trace_recording))
      c.send(ask::RecordTrace{!now.trace_recording});
    ImGui::Separator();
    if (ImGui::MenuItem("Quit", "Ctrl+Q")) c.send(ask::Quit{});
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    ImGui::MenuItem("Reference field arrows", nullptr, &settings.field_arrows);
    ImGui::MenuItem("Slice at the camera's alpha", nullptr, &settings.slice_camera);
    if (ImGui::MenuItem("Predicted trajectory", nullptr, &settings.ghost)) c.send(ask::Predict{});
    if (ImGui::MenuItem("Predict from now", nullptr, &settings.ghost_from_now))
      c.send(ask::Predict{});
    if (ImGui::MenuItem("Basin overlay", "B", now.basin_on)) c.send(ask::Basin{!now.basin_on});
    if (ImGui::MenuItem("Sweep panel", nullptr, now.sweep_open))
      c.send(ask::SweepPanel{!now.sweep_open});
    if (ImGui::BeginMenu("Plots")) {
      if (ImGui::MenuItem("Freeze the time window", "Z", !now.plots_follow))
        c.send(ask::FreezePlots{now.plots_follow});
      if (ImGui::MenuItem("Export the window's samples (CSV)", "Ctrl+D")) c.send(ask::PlotsCsv{});
      if (ImGui::MenuItem("Export the plots (PNG)", "Ctrl+P")) c.send(ask::PlotsPng{});
      ImGui::EndMenu();
    }
    if (ImGui::MenuItem("Reset task view", "F")) c.send(ask::ResetViews{});
    ImGui::Separator();
    if (ImGui::MenuItem("Comparison mode (Fig. 2)", nullptr, settings.compare))
      c.send(ask::Compare{!settings.compare});
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Help")) {
    ImGui::TextUnformatted(
        "Space pause/run, S single step, R reset, F reset view, F12 screenshot,\n"
        "B basin overlay, L log window, Z freeze the plots, E e-stop (live robot)\n"
        "Ctrl+O open a scene, Ctrl+S save it, Ctrl+D plots as CSV, Ctrl+P plots as PNG,\n"
        "Ctrl+Q quit. Escape leaves a text field or closes this.\n"
        "Ctrl+click a slider to type its value (applied on Enter).\n"
        "Task view: drag to pan, wheel to zoom, double-click to reset the view.\n"
        "Drag the goal marker to move the goal. Paused: drag the robot to set the start,\n"
        "Shift+drag to turn it. Running: drag the robot to shove it.");
    if (ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false)) ImGui::CloseCurrentPopup();
    ImGui::EndMenu();
  }
  ImGui::EndMainMenuBar();
}

void MenuPanel::overlay(PanelContext& c) {
  const Settings& settings = c.settings;
  if (open_popup_) ImGui::OpenPopup("Open scene");
  if (save_popup_) ImGui::OpenPopup("Save scene");
  open_popup_ = save_popup_ = false;
  if (ImGui::BeginPopupModal("Open scene", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    const bool enter = path_field(&open_path_);
    if (!settings.recent.empty()) ImGui::TextDisabled("recent");
    for (const std::string& r : settings.recent)
      if (ImGui::Selectable(r.c_str())) open_path_ = r;
    if (!bundled_list().empty()) ImGui::TextDisabled("bundled");
    for (const std::string& b : bundled_list())
      if (ImGui::Selectable(std::filesystem::path(b).stem().string().c_str())) open_path_ = b;
    if (action_or_cancel("Open", enter)) c.send(ask::Open{open_path_});
    ImGui::EndPopup();
  }
  if (ImGui::BeginPopupModal("Save scene", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    const bool enter = path_field(&save_path_);
    if (action_or_cancel("Save", enter)) c.send(ask::Save{save_path_});
    ImGui::EndPopup();
  }
}

}  // namespace

}  // namespace panservo::gui
