// Prints how far short of the goal the ideal closed loop comes to rest, and the largest
// per-tick rise of eta, against eps_angle and dt, over the 50 random starts of the
// Propositions test (docs/controller.md). Usage: table_stall [seconds]
#include <cstdio>
#include <cstdlib>

#include "closed_loop.hpp"

int main(int argc, char** argv) {
  using namespace panservo;
  const double T = argc > 1 ? std::atof(argv[1]) : 30.0;
  const SensorModel m = test::unit_sensor();
  const NfParams nf = test::reference_nf();
  const double ups = estimate_upsilon2(m, nf);
  std::printf(
      "Upsilon2 = %.1f\n| eps_angle | dt [ms] | worst final error [mm] | worst eta rise |\n"
      "|---|---|---|---|\n",
      ups);
  for (double eps : {0.1, 0.05, 0.02, 0.01, 0.005, 0.002})
    for (double dt : {0.002, 0.0005}) {
      std::mt19937_64 rng(7);
      std::uniform_real_distribution<double> u1(-3, 3), u2(-5, -1), ua(-1, 1);
      ControllerConfig cfg;
      cfg.gains.eps_angle = eps;
      double worst_err = 0, worst_rise = 0;
      for (int n = 0; n < 50;) {
        const Vec3 z(u1(rng), u2(rng), ua(rng));
        if (!in_visible_set(m, z)) continue;
        const Controller probe(m, nf, cfg, ups);
        const double theta = probe.evaluate_task(z, Vec3::Zero(), 0).phi_dir;
        const ControllerOutput o = probe.evaluate_task(z, Vec3::Zero(), theta);
        if (o.eta >= 1 || o.phi >= 0.9) continue;
        ++n;
        const test::LoopResult r =
            test::run_loop(m, nf, cfg, {z[0], z[1], theta, z[2], 0, 0}, dt, T, 1000);
        worst_err = std::max(worst_err, r.final_error);
        worst_rise = std::max(worst_rise, r.max_eta_increase);
      }
      std::printf("| %g | %g | %.1f | %.1e |\n", eps, dt * 1e3, worst_err * 1e3, worst_rise);
    }
}
