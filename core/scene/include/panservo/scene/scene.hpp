// Scenes: TOML files read once into typed configurations, checked against the parameter table
// (docs/scenes.md). Every refusal names the file, line, key and value. Nothing here exposes
// TOML: the core sections land in SceneConfig, each plugin's in its own typed config.
#pragma once

#include <any>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "panservo/core/params.hpp"
#include "panservo/scene/terrain.hpp"

namespace panservo {

// A scene (or --set override) that cannot be used; what() is the full message.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bounds checked before the TOML parser sees a scene file or a --set (docs/scenes.md): a key
// of at most this many dotted parts (tables included: `[a.b]` then `c.d = 1` is 4), a line of
// at most this many characters. Beyond them the parser's recursion would overflow the stack.
inline constexpr std::size_t kMaxKeyParts = 32;
inline constexpr std::size_t kMaxSceneLine = 8192;
// A scene file is read up to this size and for this long at most.
inline constexpr std::size_t kMaxSceneBytes = std::size_t{16} << 20;
inline constexpr std::chrono::seconds kMaxSceneRead{10};

struct SceneDocument;  // the parsed TOML, with source lines (scene layer only)

struct Scene : SceneConfig {
  std::string source;                  // file name, or "<default scene>"
  std::vector<std::string> overrides;  // "key=value" as given to --set
  Terrain terrain;

  // The typed configuration a section registered under `name` (section.hpp) read.
  template <class C>
  const C& section(std::string_view name) const {
    return std::any_cast<const C&>(sections.at(std::string(name)));
  }

  // Refuses `key`: "file:line: key = value: why" (or "--set key=value: ..."); the line and the
  // value come from the document, when it has the key.
  [[noreturn]] void fail(std::string_view key, std::string_view why) const;

  std::map<std::string, std::any, std::less<>> sections;
  std::shared_ptr<const SceneDocument> document;
};

// Parses and validates; throws SceneError. `source` names the text in messages.
Scene parse_scene(std::string_view text, const std::string& source,
                  const std::vector<std::string>& overrides = {});
Scene load_scene_file(const std::string& path, const std::vector<std::string>& overrides = {});
// The embedded assets/scenes/default.toml.
std::string_view default_scene_text();

// The scene as TOML: its document with every scalar parameter that differs from its default,
// or was given, written back from the typed configurations (and the goal and start).
std::string write_scene(const Scene& s);
// The same text with every number in 17 digits (what scene_hash hashes): an exact identity for
// cache keys, not shortened for people.
std::string scene_identity(const Scene& s);
// At most `n` characters of `text`, for a message: "abc..." when cut (a refusal never echoes a
// megabyte of what it refused).
std::string truncated(std::string_view text, std::size_t n = 60);

// FNV-1a 64 of write_scene(s): which scene a sweep or a baseline was made from.
std::uint64_t scene_hash(const Scene& s);

// A scalar parameter by key, read from or written into the scene's typed configurations.
// set_param checks the value against the table and returns why it refused, or empty.
std::optional<double> get_param(const Scene& s, std::string_view key);
std::string set_param(Scene& s, std::string_view key, double value);
// A vector parameter's reals ("goal.p") and a text parameter's text ("sim.plant"), as the
// typed configurations hold them; nullopt for a key of another kind.
std::optional<std::vector<double>> get_param_vector(const Scene& s, std::string_view key);
std::optional<std::string> get_param_string(const Scene& s, std::string_view key);
// A scalar with the value as text ("0.5", "kr"), as --set and --grid give it.
std::string set_param_text(Scene& s, std::string_view key, std::string_view value);

// Builds the core objects a scene describes.
Controller make_controller(const Scene& s);

}  // namespace panservo
