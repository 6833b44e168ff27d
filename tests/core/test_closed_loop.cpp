// The ideal closed loop: docs/model.md's example, Propositions 1 and 2, the branch cut of eq. 5,
// and smooth vs non-smooth orientation control (Fig. 2).
#include <gtest/gtest.h>

#include "closed_loop.hpp"

namespace panservo {
namespace {

using test::at;
using test::reference_nf;
using test::run_loop;
using test::unit_sensor;

const BodyState kExampleStart{0.8, -3.5, 1.5708, 0.25, 0, 0};

TEST(ClosedLoop, ModelExample) {
  const test::LoopResult r =
      run_loop(unit_sensor(), reference_nf(), ControllerConfig{}, kExampleStart, 0.002, 20, 5);
  ASSERT_TRUE(r.always_ok);
  // docs/model.md gives 4 decimals (theta 3): within half a unit of the last digit.
  const Sample& s3 = at(r, 3.0);
  EXPECT_NEAR(s3.x.p1, 0.1058, 5e-5);
  EXPECT_NEAR(s3.x.p2, -2.1633, 5e-5);
  EXPECT_NEAR(s3.x.alpha, 0.0337, 5e-5);
  EXPECT_NEAR(s3.x.u1, 0.7716, 5e-5);
  EXPECT_NEAR(s3.out.phi, 0.0486, 5e-5);
  EXPECT_NEAR(s3.x.theta, 2.118, 5e-4);
  const Sample& s6 = at(r, 6.0);
  EXPECT_NEAR(s6.x.p1, 0.0067, 5e-5);
  EXPECT_NEAR(s6.x.p2, -1.9771, 5e-5);
  EXPECT_NEAR(s6.out.phi, 0.0007, 5e-5);
  const Sample& s20 = at(r, 20.0);
  EXPECT_NEAR(s20.t, 20.0, 1e-9);
  EXPECT_NEAR(s20.x.p1, 0.0200, 5e-5);
  EXPECT_NEAR(s20.x.p2, -1.9927, 5e-5);
  EXPECT_NEAR(s20.x.theta, 1.922, 5e-4);
  EXPECT_NEAR(r.final_error, 0.021, 5e-4);  // the stall of eq. 5's saturation
}

TEST(ClosedLoop, ModelExampleWithLiteralAtan2) {
  ControllerConfig cfg;
  cfg.angle = AngleMode::atan2;
  const test::LoopResult r =
      run_loop(unit_sensor(), reference_nf(), cfg, kExampleStart, 0.002, 20, 5);
  EXPECT_LT(r.final_error, 1e-3);
  EXPECT_NEAR(r.samples.back().x.theta, 2 * kPi, 0.5);
}

}  // namespace
}  // namespace panservo

namespace panservo {
namespace {

// Sum of the increases of eta over consecutive samples, and the largest single one.
struct EtaRise {
  double total = 0, largest = 0;
  double angle_jump = 0;  // change of angle(Pf) at the largest rise
};
EtaRise eta_rise(const test::LoopResult& r) {
  EtaRise e;
  for (std::size_t i = 1; i < r.samples.size(); ++i) {
    const double d = r.samples[i].out.eta - r.samples[i - 1].out.eta;
    if (d <= 0) continue;
    e.total += d;
    if (d > e.largest) {
      e.largest = d;
      e.angle_jump = r.samples[i].out.angle_Pf - r.samples[i - 1].out.angle_Pf;
    }
  }
  return e;
}

// Propositions 1 and 2 on the ideal plant. Conditions: smooth/feedforward, lifted angle,
// eps_angle = 0.05, dt = 2 ms, RK4. Starts: 50 random z in V with phi(z) < 0.9 (farther out phi
// is flat and convergence takes minutes), at rest, heading theta = phi_dir so that eta0 = 0,
// keeping those with eta(0) < 1. Gains by the rule k1 ~ U[1.5, 4], k0 = 1.5 k1.
// Asserted: phi < 1 all the way, no tick raises eta by more than 1e-9 (measured: 3e-13), and
// after 30 s the camera is within 30 mm of the goal (measured: at most 28 mm, the stall of
// eq. 5's saturation; docs/controller.md).
TEST(ClosedLoop, PropositionsOneAndTwoFromRandomStarts) {
  const SensorModel m = unit_sensor();
  const NfParams nf = reference_nf();
  const double ups = estimate_upsilon2(m, nf);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u1(-3, 3), u2(-5, -1), ua(-1, 1), uk(1.5, 4);
  int runs = 0;
  double worst_rise = 0, worst_error = 0;
  while (runs < 50) {
    const Vec3 z(u1(rng), u2(rng), ua(rng));
    if (!in_visible_set(m, z)) continue;
    ControllerConfig cfg;
    cfg.gains.k1 = uk(rng);
    cfg.gains.k0 = 1.5 * cfg.gains.k1;
    const Controller probe(m, nf, cfg, ups);
    const double theta = probe.evaluate_task(z, Vec3::Zero(), 0).phi_dir;
    const ControllerOutput o0 = probe.evaluate_task(z, Vec3::Zero(), theta);
    if (o0.phi >= 0.9 || o0.eta >= 1) continue;
    ++runs;
    const test::LoopResult r = run_loop(m, nf, cfg, {z[0], z[1], theta, z[2], 0, 0}, 0.002, 30, 50);
    ASSERT_TRUE(r.always_ok) << "left V from " << z.transpose();
    EXPECT_LT(r.max_phi, 1.0);
    EXPECT_LT(r.max_eta_increase, 1e-9) << "from " << z.transpose();
    EXPECT_LT(r.final_error, 0.030) << "from " << z.transpose();
    worst_rise = std::max(worst_rise, r.max_eta_increase);
    worst_error = std::max(worst_error, r.final_error);
  }
  RecordProperty("worst_eta_rise", std::to_string(worst_rise));
  RecordProperty("worst_final_error_m", std::to_string(worst_error));
}

// docs/model.md's branch-cut example: start (-0.95, -2, -0.22), theta -0.09, k0 = 3, k1 = 2,
// eps_angle 0.05, dt 2 ms. The literal atan2 makes eta jump exactly where angle(Pf) jumps by
// 2 pi; with the lifted angle the rises are rounding.
TEST(ClosedLoop, LiteralAtan2MakesEtaJumpAtTheBranchCut) {
  const BodyState start{-0.95, -2, -0.09, -0.22, 0, 0};
  ControllerConfig cfg;
  cfg.angle = AngleMode::atan2;
  const EtaRise literal = eta_rise(run_loop(unit_sensor(), reference_nf(), cfg, start, 0.002, 20));
  EXPECT_GT(literal.total, 50.0);
  EXPECT_NEAR(std::abs(literal.angle_jump), 2 * kPi, 0.5);
  cfg.angle = AngleMode::lifted;
  const EtaRise lifted = eta_rise(run_loop(unit_sensor(), reference_nf(), cfg, start, 0.002, 20));
  EXPECT_LT(lifted.total, 1e-9);
}

// Fig. 2: the smooth orientation controller has a preferred heading (it always drives forward
// and, from one start position, ends at about the same heading whatever the initial one); the
// non-smooth one is bidirectional (it backs up when the goal is behind and keeps the heading
// within pi of where it started). Measured figures: docs/controller.md.
TEST(ClosedLoop, SmoothHasAPreferredHeadingNonsmoothIsBidirectional) {
  const SensorModel m = unit_sensor();
  const NfParams nf = reference_nf();
  const Vec3 starts[] = {
      {0.8, -3.5, 0.25}, {-0.8, -3.2, -0.2}, {0.5, -2.6, 0.1}, {-1.2, -2.5, -0.4}};
  const double headings[] = {0.0, 1.57, 3.14, -1.57};
  for (const Vec3& s : starts) {
    double smooth_lo = 1e9, smooth_hi = -1e9;
    int backed_up = 0;
    for (double th : headings) {
      for (Orientation o : {Orientation::smooth, Orientation::nonsmooth}) {
        ControllerConfig cfg;
        cfg.orientation = o;
        const test::LoopResult r =
            run_loop(m, nf, cfg, {s[0], s[1], th, s[2], 0, 0}, 0.002, 20, 10);
        double min_u1 = 0;
        for (const Sample& x : r.samples) min_u1 = std::min(min_u1, x.x.u1);
        const double final_heading = wrap_angle(r.samples.back().x.theta);
        EXPECT_LT(r.final_error, 0.03);
        if (o == Orientation::smooth) {
          EXPECT_GT(min_u1, -0.25) << "smooth backed up from " << s.transpose() << " " << th;
          smooth_lo = std::min(smooth_lo, final_heading);
          smooth_hi = std::max(smooth_hi, final_heading);
        } else if (min_u1 < -0.5) {
          ++backed_up;
        }
      }
    }
    EXPECT_LT(smooth_hi - smooth_lo, 0.7) << "from " << s.transpose();
    EXPECT_GE(backed_up, 1) << "from " << s.transpose();
  }
}

}  // namespace
}  // namespace panservo
