#include "settings.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <variant>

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

namespace {

// Every key of gui.toml but `recent`, once: its name and the member it is read into and written
// from (load_settings and save_settings both walk this table).
using Member =
    std::variant<double Settings::*, bool Settings::*, int Settings::*, float Settings::*>;
struct Key {
  const char* name;
  Member member;
};
const Key kKeys[] = {{"rtf", &Settings::rtf},
                     {"field_arrows", &Settings::field_arrows},
                     {"slice_camera", &Settings::slice_camera},
                     {"ghost", &Settings::ghost},
                     {"ghost_from_now", &Settings::ghost_from_now},
                     {"ghost_horizon", &Settings::ghost_horizon},
                     {"compare", &Settings::compare},
                     {"compare_lanes", &Settings::compare_lanes},
                     {"left_width", &Settings::left_width},
                     {"right_width", &Settings::right_width},
                     {"image_height", &Settings::image_height},
                     {"window_w", &Settings::window_w},
                     {"window_h", &Settings::window_h}};

}  // namespace

Settings load_settings(const std::string& dir) {
  Settings s;
  const std::string path = dir + "/gui.toml";
  if (!std::filesystem::exists(path)) return s;
  try {
    const toml::table t = toml::parse_file(path);
    for (const Key& k : kKeys)
      std::visit([&](auto m) { s.*m = t[k.name].value_or(s.*m); }, k.member);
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
  // A size that is not one (a hand-edited file) is no size: the window fits the screen.
  if (s.window_w < 1 || s.window_h < 1 || s.window_w > 100000 || s.window_h > 100000)
    s.window_w = s.window_h = 0;
  return s;
}

void save_settings(const std::string& dir, const Settings& s) {
  toml::table t;
  for (const Key& k : kKeys)
    std::visit([&](auto m) { t.insert_or_assign(k.name, s.*m); }, k.member);
  toml::array recent;
  for (const std::string& r : s.recent) recent.push_back(r);
  t.insert_or_assign("recent", recent);
  std::ofstream out(dir + "/gui.toml");
  out << t << "\n";
}

}  // namespace panservo::gui
