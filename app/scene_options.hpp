// The options every scene-driven subcommand shares: --scene and --set.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "command.hpp"
#include "panservo/scene/keys.hpp"
#include "panservo/scene/scene.hpp"

namespace panservo {

struct SceneOptions {
  std::string path;  // empty: the embedded default scene
  std::vector<std::string> overrides;
  long long seed = -1;  // --seed: the same as --set sim.seed=N

  // `with_seed`: also --seed (sim.seed); a command whose --seed means something else says no.
  void add_to(CLI::App& sub, bool with_seed = true) {
    sub.add_option("--scene", path,
                   "Scene file (TOML, docs/scenes.md); default: the built-in "
                   "assets/scenes/default.toml")
        ->check(CLI::ExistingFile);
    sub.add_option("--set", overrides,
                   "Override a scene key, e.g. --set controller.k0=4 --set nf.kind=kr; "
                   "validated like the file")
        ->type_name("KEY=VALUE");
    if (!with_seed) return;
    sub.add_option("--seed", seed,
                   "Seed of the scene's random disturbances and noise "
                   "(sim.seed); same scene and seed, same trace bytes")
        ->check(whole_in(0, std::numeric_limits<long long>::max()));
  }
  Scene load() const {
    std::vector<std::string> all = overrides;
    if (seed >= 0) all.push_back(assignment(keys::kSimSeed, std::to_string(seed)));
    return path.empty() ? parse_scene(default_scene_text(), "<default scene>", all)
                        : load_scene_file(path, all);
  }
};

}  // namespace panservo
