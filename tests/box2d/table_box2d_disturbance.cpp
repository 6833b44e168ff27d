// Measures how the success rate falls as the random disturbance grows (docs/box2d.md, like
// the paper's Fig. 4): good-traction.toml, 20 seeds per level, force_std as given and
// torque_std = 0.2 m x force_std, tau 0.5 s. A run succeeds when it never loses the landmark
// and the camera's RMS distance to the goal over the last 5 s is under 5 cm.
//   table_box2d_disturbance [force_std ...]
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "box2d_util.hpp"

int main(int argc, char** argv) {
  using namespace panservo;
  std::vector<double> levels;
  for (int i = 1; i < argc; ++i) levels.push_back(std::atof(argv[i]));
  if (levels.empty()) levels = {0, 5, 10, 15, 20, 25, 30, 40, 60};
  constexpr int kSeeds = 20;
  std::printf(
      "| force_std [N] | torque_std [N m] | converged | landmark lost in | worst RMS error, last 5 "
      "s, runs that kept the landmark [m] "
      "|\n");
  std::printf("|---|---|---|---|---|\n");
  for (double f : levels) {
    int ok = 0, lost = 0;
    double worst = 0;
    for (int seed = 0; seed < kSeeds; ++seed) {
      const Scene sc = load_scene_file(test::scene_path("good-traction.toml"),
                                       {"disturbance.force_std=" + std::to_string(f),
                                        "disturbance.torque_std=" + std::to_string(0.2 * f),
                                        "disturbance.tau=0.5", "sim.seed=" + std::to_string(seed)});
      const test::RunSummary r = test::run_scene(sc);
      const bool arrived = r.tail_rms < 0.05;
      if (r.landmark_lost > 0) ++lost;
      if (arrived && r.landmark_lost == 0) ++ok;
      if (r.landmark_lost == 0) worst = std::max(worst, r.tail_rms);
    }
    std::printf("| %g | %g | %d/%d | %d/%d | %.4f |\n", f, 0.2 * f, ok, kSeeds, lost, kSeeds,
                worst);
  }
  return 0;
}
