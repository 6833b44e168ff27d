// robot_bench [N]: the time of one controller evaluation on this computer (or, under qemu, the
// emulator's: an indication only), over N evaluations at the reference states (docs/robot.md).
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "reference_states.hpp"

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 100000;
  if (n <= 0) {
    std::fprintf(stderr, "usage: robot_bench [N > 0]\n");
    return 2;
  }
  (void)panservo::test::run_evaluations(n / 10 + 1);  // warm up
  const auto t0 = std::chrono::steady_clock::now();
  const double sum = panservo::test::run_evaluations(n);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%d evaluations in %.3f s: %.3f us each, %.0f per second (checksum %g)\n", n, s,
              s / n * 1e6, n / s, sum);
  return 0;
}
