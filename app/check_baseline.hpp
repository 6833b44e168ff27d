// A baseline folder of `panservo check` (docs/regression.md): PNG frames and baseline.toml, the
// manifest saying what they were made from, when each frame was taken and how much a frame may
// differ.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "panservo/render/image_compare.hpp"

namespace panservo {

// The tolerance as given: on the command line or in a manifest; unset fields fall through.
struct ToleranceSpec {
  std::optional<int> threshold, border;
  std::optional<double> max_share;
  std::optional<bool> edge_mask;

  // Fields set here replace those of `base`.
  render::ImageTolerance over(const render::ImageTolerance& base) const;
  // Fields set in `o` replace these.
  ToleranceSpec merged(const ToleranceSpec& o) const;
  // Why a field is out of range, or empty.
  std::string check() const;
};

struct BaselineFrame {
  std::string file;             // frame_00030.png, in the baseline folder
  double t = 0;                 // simulated time [s]
  std::uint64_t hash = 0;       // render::pixel_hash of the frame as made
  std::uint64_t file_hash = 0;  // render::file_hash of its PNG as written
};

struct BaselineManifest {
  int format = 1;
  std::string panservo;          // version that made it
  std::string renderer;          // GL_RENDERER that made it
  std::string scene;             // the scene file it was made from (for people; the hash decides)
  std::uint64_t scene_hash = 0;  // scene_hash() of the scene with its --set
  int width = 0, height = 0;
  std::string view;
  double fps = 0;
  ToleranceSpec tolerance;
  std::vector<BaselineFrame> frames;
};

inline constexpr const char* kManifestName = "baseline.toml";

// Reads DIR/baseline.toml; throws std::invalid_argument naming file, line and key.
BaselineManifest read_manifest(const std::string& dir);
std::string manifest_toml(const BaselineManifest& m);

std::string hex64(std::uint64_t v);

}  // namespace panservo
