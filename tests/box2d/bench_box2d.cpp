// Real-time factor of the Box2D back-end with the controller (docs/box2d.md, "Performance"):
// good-traction.toml (1 kHz physics, 100 Hz control, 30 Hz camera), 20 s simulated, no trace.
// Prints the best of N repetitions (default 10) and the cost per physics step.
//   bench_box2d [repetitions] [scene.toml]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "box2d_util.hpp"

int main(int argc, char** argv) {
  using namespace panservo;
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 10;
  const std::string path = argc > 2 ? argv[2] : test::scene_path("good-traction.toml");
  const Scene sc = load_scene_file(path);
  double best = 1e300, simulated = 0;
  const double physics_hz = *get_param(sc, "sim.physics_hz");
  for (int i = 0; i < reps; ++i) {
    Session s(sc);
    const auto t0 = std::chrono::steady_clock::now();
    s.run_to_end();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, wall);
    simulated = s.runner().time();
  }
  const double steps = simulated * physics_hz;
  std::printf(
      "%s: %.1f s simulated in %.4f s (best of %d): %.0fx real time, %.2f us per physics "
      "step with the controller\n",
      path.c_str(), simulated, best, reps, simulated / best, 1e6 * best / steps);
  return 0;
}
