// The options every scene-driven subcommand shares: --scene and --set.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "panservo/app/scene.hpp"

namespace panservo {

struct SceneOptions {
  std::string path;  // empty: the embedded default scene
  std::vector<std::string> overrides;

  void add_to(CLI::App& sub) {
    sub.add_option("--scene", path, "Scene file (TOML, docs/scenes.md); default: the built-in "
                                    "assets/scenes/default.toml")
        ->check(CLI::ExistingFile);
    sub.add_option("--set", overrides,
                   "Override a scene key, e.g. --set controller.k0=4 --set nf.kind=kr; "
                   "validated like the file")
        ->type_name("KEY=VALUE");
  }
  Scene load() const {
    return path.empty() ? parse_scene(default_scene_text(), "<default scene>", overrides)
                        : load_scene_file(path, overrides);
  }
};

}  // namespace panservo
