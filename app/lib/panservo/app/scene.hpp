// Scenes: TOML files read with toml++ and validated against a schema (docs/scenes.md).
// Every refusal names the file, line, key and value.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "panservo/core/controller.hpp"

namespace panservo {

// A scene (or --set override) that cannot be used; what() is the full message.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class KeyType { number, integer, string, boolean, array, table_array };

// One allowed key. Keys inside arrays of tables are written "terrain.patch[].friction".
struct KeySpec {
  std::string path;
  KeyType type;
};
// Back-ends add the keys of their own sections (at static initialisation).
void register_scene_keys(std::initializer_list<KeySpec> keys);

struct SimSettings {
  std::string plant = "ideal";
  double dt = 0.002;           // integration step of the ideal plant [s]
  double duration = 20.0;      // [s]
  double sample_every = 0.01;  // trace row period [s]
  std::uint64_t seed = 0;      // random disturbances and sensor noise
};

struct Scene {
  std::string source;  // file name, or "<default scene>"
  SensorModel sensor;
  double half_fov_deg = 45.0;
  NfParams nf;
  ControllerConfig controller;
  BodyState initial;
  SimSettings sim;
  toml::table table;  // the whole validated document, overrides applied, for back-ends

  // Builds the error message for `key` at `node` (file:line, or the --set that gave it).
  [[noreturn]] void fail(std::string_view key, const toml::node* node, std::string_view why) const;
  // The node at a dotted path, or null.
  const toml::node* find(std::string_view key) const;
  // Number at `key` (default when absent), refused when not finite or not in [lo, hi]
  // (lo_open/hi_open exclude the ends).
  double number(std::string_view key, double def, double lo = -1e300, double hi = 1e300,
                bool lo_open = false, bool hi_open = false) const;
  double positive(std::string_view key, double def) const {
    return number(key, def, 0.0, 1e300, true);
  }

  std::vector<std::string> overrides;  // "key=value" as given to --set
};

// Parses and validates; throws SceneError. `source` names the text in messages.
Scene parse_scene(std::string_view text, const std::string& source,
                  const std::vector<std::string>& overrides = {});
Scene load_scene_file(const std::string& path, const std::vector<std::string>& overrides = {});
// The embedded assets/scenes/default.toml.
std::string_view default_scene_text();

// Builds the core objects a scene describes.
Controller make_controller(const Scene& s);

}  // namespace panservo
