// The ideal closed loop: MODEL.md's example, Propositions 1 and 2, the branch cut of eq. 5,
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
  // MODEL.md gives 4 decimals (theta 3): within half a unit of the last digit.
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
