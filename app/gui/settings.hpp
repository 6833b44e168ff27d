// App settings that persist between runs (Box2D testbed style: one struct owns every UI
// toggle), stored as TOML next to Dear ImGui's window layout file.
#pragma once

#include <string>
#include <vector>

namespace panservo::gui {

struct Settings {
  double rtf = 1.0;  // real-time factor
  bool field_arrows = false;
  bool slice_camera = false;  // phi slice at the camera's alpha instead of the goal's
  bool ghost = true;
  bool ghost_from_now = false;  // predict from the current state instead of the start
  double ghost_horizon = 10.0;  // [s]
  bool compare = false;
  int compare_lanes = 3;
  float left_width = 330, right_width = 520, image_height = 230;  // panel sizes [px]
  int window_w = 0, window_h = 0;   // the window's last size; 0: none (fit the screen)
  std::vector<std::string> recent;  // most recent first

  void add_recent(const std::string& path);
};

// The folder for settings: $PANSERVO_CONFIG_DIR, else $XDG_CONFIG_HOME/panservo, else
// $HOME/.config/panservo. Created when missing.
std::string config_dir();
// Loads dir/gui.toml; missing or unreadable files give the defaults (with a warning on stderr
// for a malformed one: settings are a convenience, never a reason not to start).
Settings load_settings(const std::string& dir);
void save_settings(const std::string& dir, const Settings& s);

}  // namespace panservo::gui
