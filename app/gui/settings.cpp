#include "settings.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <toml++/toml.h>

namespace panservo::gui {

void Settings::add_recent(const std::string& path) {
  const std::string abs = std::filesystem::absolute(path).lexically_normal().string();
  recent.erase(std::remove(recent.begin(), recent.end(), abs), recent.end());
  recent.insert(recent.begin(), abs);
  if (recent.size() > 8) recent.resize(8);
}

std::string config_dir() {
  std::filesystem::path dir;
  if (const char* p = std::getenv("PANSERVO_CONFIG_DIR"); p && *p)
    dir = p;
  else if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x)
    dir = std::filesystem::path(x) / "panservo";
  else if (const char* h = std::getenv("HOME"); h && *h)
    dir = std::filesystem::path(h) / ".config" / "panservo";
  else
    dir = ".panservo";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  return dir.string();
}

Settings load_settings(const std::string& dir) {
  Settings s;
  const std::string path = dir + "/gui.toml";
  if (!std::filesystem::exists(path)) return s;
  try {
    const toml::table t = toml::parse_file(path);
    s.rtf = t["rtf"].value_or(s.rtf);
    s.field_arrows = t["field_arrows"].value_or(s.field_arrows);
    s.slice_camera = t["slice_camera"].value_or(s.slice_camera);
    s.ghost = t["ghost"].value_or(s.ghost);
    s.ghost_from_now = t["ghost_from_now"].value_or(s.ghost_from_now);
    s.ghost_horizon = t["ghost_horizon"].value_or(s.ghost_horizon);
    s.compare = t["compare"].value_or(s.compare);
    s.compare_lanes = t["compare_lanes"].value_or(s.compare_lanes);
    s.left_width = t["left_width"].value_or(s.left_width);
    s.right_width = t["right_width"].value_or(s.right_width);
    s.image_height = t["image_height"].value_or(s.image_height);
    s.window_w = t["window_w"].value_or(s.window_w);
    s.window_h = t["window_h"].value_or(s.window_h);
    if (const toml::array* r = t["recent"].as_array())
      for (const auto& e : *r)
        if (auto v = e.value<std::string>()) s.recent.push_back(*v);
  } catch (const toml::parse_error& e) {
    std::fprintf(stderr, "panservo gui: ignoring %s:%u: %s\n", path.c_str(),
                 static_cast<unsigned>(e.source().begin.line),
                 std::string(e.description()).c_str());
    return Settings{};
  }
  s.compare_lanes = std::clamp(s.compare_lanes, 2, 3);
  s.ghost_horizon = std::clamp(s.ghost_horizon, 1.0, 60.0);
  s.rtf = std::clamp(s.rtf, 0.01, 100.0);
  return s;
}

void save_settings(const std::string& dir, const Settings& s) {
  toml::array recent;
  for (const std::string& r : s.recent) recent.push_back(r);
  const toml::table t{{"rtf", s.rtf},
                      {"field_arrows", s.field_arrows},
                      {"slice_camera", s.slice_camera},
                      {"ghost", s.ghost},
                      {"ghost_from_now", s.ghost_from_now},
                      {"ghost_horizon", s.ghost_horizon},
                      {"compare", s.compare},
                      {"compare_lanes", s.compare_lanes},
                      {"left_width", s.left_width},
                      {"right_width", s.right_width},
                      {"image_height", s.image_height},
                      {"window_w", s.window_w},
                      {"window_h", s.window_h},
                      {"recent", recent}};
  std::ofstream out(dir + "/gui.toml");
  out << t << "\n";
}

}  // namespace panservo::gui
