// The Box2D back-end (docs/box2d.md) on its scenes: real Box2D, real controller.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "box2d_backend.hpp"
#include "box2d_util.hpp"
#include "panservo/scene/backends.hpp"
#include "panservo/scene/terrain.hpp"

namespace panservo {
namespace {

using test::run_scene;
using test::RunSummary;
using test::scene_path;

constexpr double kDeg = kPi / 180;

Scene scene(const std::string& name, const std::vector<std::string>& ov = {}) {
  return load_scene_file(scene_path(name), ov);
}

// A back-end built directly from a scene's config, with `edit` applied first.
template <class F>
Box2dBackend backend_for(const std::string& name, F edit, const std::vector<std::string>& ov = {}) {
  Box2dConfig c = box2d_config(scene(name, ov));
  edit(c);
  return Box2dBackend(c);
}

TEST(Box2d, RegisteredWithItsControlPeriod) {
  const Scene s = scene("good-traction.toml", {"controller.rate_hz=200"});
  BackendInstance b = make_backend(s);
  ASSERT_TRUE(b.backend);
  EXPECT_STREQ(b.backend->name(), "box2d");
  EXPECT_DOUBLE_EQ(b.control_dt, 1.0 / 200);
  EXPECT_GE(b.backend->extra_count(), 6);
  EXPECT_EQ(test::extra_index(*b.backend, "slab_x"), 4);
}

// The first test. Fair comparison: the ideal plant runs its controller every
// sim.dt = 2 ms (RK4), so the Box2D run uses controller.rate_hz = 500 and a camera frame every
// physics step (sensor.camera_hz = 1000), no latency, noise or drift. Gains: good-traction.toml
// (k0 = 3, k1 = 3, eps_angle = 0.03, lifted angle, smooth/feedforward), default start.
TEST(Box2d, TracksTheIdealPlantOnGoodTraction) {
  const Scene s = scene("good-traction.toml", {"controller.rate_hz=500", "sensor.camera_hz=1000"});
  Session box(s), ideal(s, "ideal");
  ASSERT_DOUBLE_EQ(box.control_dt(), ideal.control_dt());
  ASSERT_EQ(box.total_ticks(), ideal.total_ticks());
  double max_dp = 0, max_dalpha = 0;
  for (std::int64_t k = 0; k <= box.total_ticks(); ++k) {
    const BodyState a = box.backend().state(), b = ideal.backend().state();
    max_dp = std::max(max_dp, std::hypot(a.p1 - b.p1, a.p2 - b.p2));
    max_dalpha = std::max(max_dalpha, std::abs(a.alpha - b.alpha));
    if (k == box.total_ticks()) break;
    box.runner().step();
    ideal.runner().step();
  }
  EXPECT_LT(max_dp, 0.02);
  EXPECT_LT(max_dalpha, 1 * kDeg);
  const GoalError e = goal_error(s, box.backend().state());
  EXPECT_LT(e.position, 0.02);
  EXPECT_LT(e.alpha, 1 * kDeg);
  EXPECT_EQ(box.runner().stats().landmark_lost, 0);
  RecordProperty("max_dp_m", std::to_string(max_dp));
  RecordProperty("max_dalpha_deg", std::to_string(max_dalpha / kDeg));
}

// Good traction at the scene's own settings (100 Hz control, 30 Hz camera): no slip to speak
// of (the residual is one physics step's turn, u1 u2 / physics_hz, under 1 mm/s).
TEST(Box2d, GoodTractionDoesNotSlip) {
  const RunSummary r = run_scene(scene("good-traction.toml"));
  EXPECT_LT(r.max_abs_slip, 0.005);
  EXPECT_LT(r.final_error.position, 0.02);
  EXPECT_EQ(r.landmark_lost, 0);
  EXPECT_TRUE(r.finite);
}

// Slippery (mu = 0.1): the controller asks up to 1.7 m/s^2 fore-aft, the traction gives
// 0.98 m/s^2, and while the drive uses it all the feet hold nothing sideways, so the body
// skids in its turns. Threshold 5 cm/s: fifty times the good-traction residual above, and a
// skid of 5 cm in a second of turning.
TEST(Box2d, SlipperySlipsAndStillConverges) {
  const RunSummary r = run_scene(scene("slippery.toml"));
  EXPECT_GT(r.max_abs_slip, 0.05);
  EXPECT_LT(r.final_error.position, 0.03);
  EXPECT_LT(r.final_error.alpha, 1 * kDeg);
  EXPECT_EQ(r.landmark_lost, 0);
  EXPECT_TRUE(r.finite);
}

TEST(Box2d, ShiftingSlabsMoveUnderTheRobot) {
  const Scene s = scene("shifting.toml");
  const Terrain t = s.terrain;
  ASSERT_EQ(t.slabs.size(), 2u);
  const RunSummary r = run_scene(s);
  EXPECT_GT(r.ticks_on_slab, 50);  // it does cross them
  ASSERT_EQ(r.final_movable.size(), 2u);
  // Every slab was pushed: moved by more than 1 cm or turned by more than 1 degree.
  for (const Vec3& pose : r.final_movable)
    EXPECT_TRUE(pose.head<2>().norm() > 0.01 || std::abs(pose[2]) > 1 * kDeg) << pose.transpose();
  EXPECT_LT(r.final_error.position, 0.03);
  EXPECT_EQ(r.landmark_lost, 0);
}

TEST(Box2d, PushedSkidsAndRecovers) {
  const RunSummary r = run_scene(scene("pushed.toml"));
  // 120 N against a 69 N traction limit for 0.25 s: the body skids sideways at tens of cm/s.
  EXPECT_GT(r.max_abs_v_lat, 0.2);
  EXPECT_LT(r.final_error.position, 0.03);
  EXPECT_EQ(r.landmark_lost, 0);
}

// The disturbance test: 20 seeds of moderate random disturbance on good traction
// (force_std 10 N, torque_std 2 N m, tau 0.5 s: the force's 3-sigma peaks, 30 N, stay under
// the drive's 40 N and the traction's mu m g = 69 N; docs/box2d.md has where that stops
// holding) all converge and stay, without losing the landmark.
TEST(Box2d, TwentySeedsOfModerateDisturbanceConverge) {
  for (int seed = 0; seed < 20; ++seed) {
    const RunSummary r = run_scene(
        scene("good-traction.toml", {"disturbance.force_std=10", "disturbance.torque_std=2",
                                     "disturbance.tau=0.5", "sim.seed=" + std::to_string(seed)}));
    EXPECT_EQ(r.landmark_lost, 0) << "seed " << seed;
    EXPECT_LT(r.tail_rms, 0.05) << "seed " << seed;  // stays near the goal, last 5 s
    EXPECT_TRUE(r.finite) << "seed " << seed;
  }
}

TEST(Box2d, BrakeStopsBodyAndPan) {
  Box2dBackend b = backend_for("good-traction.toml", [](Box2dConfig& c) {
    c.start.u1 = 0.6;
    c.start.alphadot = 0.4;
  });
  EXPECT_NEAR(b.state().u1, 0.6, 1e-5);
  EXPECT_NEAR(b.state().alphadot, 0.4, 1e-5);
  for (int i = 0; i < 200; ++i) b.advance(0.01, Controller::safe_command(), nullptr);  // 2 s
  EXPECT_LT(std::abs(b.state().u1), 0.01);  // e^(-2 / 0.25) = 3e-4 of the start
  EXPECT_LT(std::abs(b.state().alphadot), 0.01);
  const double theta = b.state().theta;
  b.advance(0.5, Controller::safe_command(), nullptr);
  EXPECT_NEAR(b.state().theta, theta, 1e-3);  // u2 = 0 held
}

TEST(Box2d, CommandsRealiseEquationsOneToFour) {
  // Held v1, v3, u2 on good traction: u1 = v1 t, alphadot = v3 t, thetadot = u2.
  Box2dBackend b = backend_for("good-traction.toml", [](Box2dConfig&) {});
  const BodyState x0 = b.state();
  const Command u{0.5, 0.3, 0.4, false};
  b.advance(1.0, u, nullptr);
  const BodyState x = b.state();
  EXPECT_NEAR(x.u1, 0.5, 2e-3);
  EXPECT_NEAR(x.alphadot, 0.3, 2e-3);
  EXPECT_NEAR(x.theta - x0.theta, 0.4, 5e-3);
  EXPECT_NEAR(x.alpha - x0.alpha, 0.15, 2e-3);  // alpha in world coordinates, eq. 2
}

TEST(Box2d, NonFiniteCommandBrakes) {
  Box2dBackend b = backend_for("good-traction.toml", [](Box2dConfig& c) { c.start.u1 = 0.5; });
  for (int i = 0; i < 200; ++i) b.advance(0.01, {std::nan(""), 0, 0, false}, nullptr);
  EXPECT_LT(std::abs(b.state().u1), 0.01);
  EXPECT_TRUE(std::isfinite(b.state().p1));
}

TEST(Box2d, MeasurementIsTheSensorMapOfTheCamera) {
  Box2dBackend b = backend_for("good-traction.toml", [](Box2dConfig& c) {
    c.camera.rate_hz = 1000;
    c.start.u1 = 0.2;
    c.start.alphadot = 0.1;
  });
  b.advance(0.1, {0.1, 0.05, 0.3, false}, nullptr);
  const Measurement m = b.measure();
  const BodyState x = b.state();
  const Measurement exact = measure_state(b.config().sensor, x, b.time());
  EXPECT_TRUE(m.valid);
  EXPECT_NEAR((m.y - exact.y).norm(), 0, 1e-5);  // Box2D works in float
  EXPECT_NEAR((m.ydot - exact.ydot).norm(), 0, 1e-4);
  EXPECT_NEAR(m.theta, x.theta, 1e-6);
}

TEST(Box2d, CameraHoldsFramesAndDelaysThem) {
  Box2dBackend b = backend_for("good-traction.toml", [](Box2dConfig& c) {
    c.camera.rate_hz = 30;
    c.camera.latency = 0.05;
    c.start.u1 = 0.3;
  });
  Vec3 y_prev = b.measure().y;
  int changes = 0;
  for (int k = 1; k <= 100; ++k) {  // 1 s in 10 ms ticks
    b.advance(0.01, {0, 0, 0, false}, nullptr);
    const Measurement m = b.measure();
    // The newest frame captured at least `latency` ago. Frame k is due at k / 30 s and taken
    // at the first 1 ms physics step from then on.
    const double t = b.time();
    double expect = 0;
    for (int f = 0;; ++f) {
      const double taken = std::ceil(f * 1000.0 / 30 - 1e-9) / 1000;
      if (taken + 0.05 > t + 1e-9) break;
      expect = taken;
    }
    EXPECT_NEAR(m.t, expect, 1e-9) << "t = " << t;
    if ((m.y - y_prev).norm() > 0) ++changes;
    y_prev = m.y;
  }
  EXPECT_GE(changes, 27);  // about 30 new frames a second, each held for 3-4 ticks
  EXPECT_LE(changes, 31);
}

TEST(Box2d, ImageNoiseHasTheGivenDeviationAndGyroDrifts) {
  Box2dBackend b = backend_for("good-traction.toml", [](Box2dConfig& c) {
    c.camera.rate_hz = 100;
    c.camera.noise = 0.01;
    c.camera.gyro_drift = 0.002;
  });
  double sum2 = 0;
  int n = 0;
  for (int k = 0; k < 2000; ++k) {
    b.advance(0.01, {0, 0, 0, false}, nullptr);
    const Measurement m = b.measure();
    const Measurement exact = measure_state(b.config().sensor, b.state(), b.time());
    sum2 += (m.y - exact.y).squaredNorm();
    n += 3;
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.01, 0.0008);  // 6000 samples: 1.3% standard error
  EXPECT_NEAR(b.measure().theta - b.state().theta, 0.002 * 20, 1e-5);
}

TEST(Box2d, InvalidWhenTheBeaconLeavesTheView) {
  // Pan away at 1 rad/s^2: the features leave the field of view and the measurement says so.
  Box2dBackend b =
      backend_for("good-traction.toml", [](Box2dConfig& c) { c.camera.rate_hz = 1000; });
  EXPECT_TRUE(b.measure().valid);
  bool lost = false;
  for (int k = 0; k < 300 && !lost; ++k) {
    b.advance(0.01, {0, 1.0, 0, false}, nullptr);
    lost = !b.measure().valid;
  }
  EXPECT_TRUE(lost);
  const Measurement m = b.measure();
  EXPECT_TRUE(m.y.allFinite());
  EXPECT_TRUE(m.ydot.allFinite());
}

TEST(Box2d, ObstaclesStopTheRobot) {
  // A wall across x = 1.2 .. 1.4: the robot driven along +x stops at it.
  Box2dBackend b = backend_for("good-traction.toml", [](Box2dConfig& c) {
    c.start.theta = 0;
    c.terrain.obstacles.push_back({{{1.2, -4.5}, {1.4, -4.5}, {1.4, -2.5}, {1.2, -2.5}}});
  });
  for (int k = 0; k < 300; ++k) b.advance(0.01, {0.5, 0, 0, false}, nullptr);
  // Front face (p1 + length/2) at the wall, give or take Box2D's 1 cm polygon skin.
  EXPECT_LT(b.state().p1 + 0.25, 1.2 + 0.005);
  EXPECT_GT(b.state().p1 + 0.25, 1.2 - 0.03);
}

TEST(Box2d, PatchesSetTheFrictionUnderfoot) {
  Box2dBackend b = backend_for("slippery.toml", [](Box2dConfig&) {});
  std::vector<double> ex(b.extra_count());
  b.advance(0.01, {}, nullptr);
  b.extras(ex.data());
  EXPECT_DOUBLE_EQ(ex[test::extra_index(b, "mu")], 0.1);
  Box2dBackend g = backend_for("good-traction.toml", [](Box2dConfig&) {});
  g.advance(0.01, {}, nullptr);
  g.extras(ex.data());
  EXPECT_DOUBLE_EQ(ex[test::extra_index(g, "mu")], 0.8);
  EXPECT_TRUE(std::isnan(ex[test::extra_index(g, "slab_x")]));  // no slab under it
}

TEST(Box2d, SameSeedSameRunOtherSeedOtherRun) {
  auto final_state = [](int seed) {
    Session s(scene("pushed.toml", {"sim.seed=" + std::to_string(seed), "sim.duration=3"}));
    s.run_to_end();
    return s.backend().state();
  };
  const BodyState a = final_state(3), b = final_state(3), c = final_state(4);
  EXPECT_EQ(a.p1, b.p1);
  EXPECT_EQ(a.p2, b.p2);
  EXPECT_EQ(a.theta, b.theta);
  EXPECT_NE(a.p1, c.p1);
}

TEST(Box2d, ResetRestartsTheWorld) {
  Box2dBackend b = backend_for("shifting.toml", [](Box2dConfig&) {});
  const BodyState x0 = b.state();
  b.advance(1.0, {0.5, 0, 0.2, false}, nullptr);
  b.reset(x0);
  EXPECT_EQ(b.time(), 0);
  EXPECT_NEAR(b.state().p1, x0.p1, 1e-6);
  EXPECT_EQ(b.movable_pose(0), Vec3::Zero());
}

// Scene checks of the back-end's own keys.
TEST(Box2d, RefusesBadKeys) {
  auto message = [](const std::vector<std::string>& ov) -> std::string {
    try {
      (void)make_backend(scene("good-traction.toml", ov));
    } catch (const SceneError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message({"controller.rate_hz=300"}).find("controller.rate_hz"), std::string::npos);
  EXPECT_NE(message({"robot.mass=0"}).find("robot.mass = 0: must be positive"), std::string::npos);
  EXPECT_NE(message({"sensor.noise=-1"}).find("sensor.noise"), std::string::npos);
  EXPECT_NE(message({"disturbance.tau=0"}).find("disturbance.tau"), std::string::npos);
  EXPECT_EQ(message({"controller.rate_hz=250"}), "");
}

}  // namespace
}  // namespace panservo

namespace panservo {
namespace {

// The GUI's hooks: a hand (mouse joint) pulls the body, saturation is named, live parameters
// are range-checked.
TEST(Box2dGuiHooks, HandPullsTheRobotAndLimitsAreNamed) {
  Box2dBackend b = backend_for("good-traction.toml", [](Box2dConfig&) {});
  const BodyState x0 = b.state();
  const Vec2 target(x0.p1 + 0.5, x0.p2);
  ASSERT_TRUE(b.drag_to(&target));
  const Command hold{0, 0, 0, false};
  for (int i = 0; i < 100; ++i) b.advance(0.01, hold, nullptr);  // 1 s
  EXPECT_GT(b.state().p1 - x0.p1, 0.3) << "the hand did not pull the body";
  ASSERT_TRUE(b.drag_to(nullptr));
  // A forward acceleration far beyond traction and the drive force.
  b.advance(0.01, Command{200, 0, 0, false}, nullptr);
  ASSERT_NE(b.saturated(), nullptr);
  EXPECT_TRUE(std::string(b.saturated()) == "drive force" ||
              std::string(b.saturated()) == "traction")
      << b.saturated();
  b.advance(0.01, hold, nullptr);
  b.advance(0.01, hold, nullptr);
  EXPECT_EQ(b.saturated(), nullptr);

  // Live parameters by key, checked against the parameter table.
  ASSERT_TRUE(b.param("terrain.default_friction").has_value());
  ASSERT_TRUE(b.param("disturbance.force_std").has_value());
  EXPECT_FALSE(b.param("robot.mass").has_value()) << "not live";
  EXPECT_TRUE(b.set_param("terrain.default_friction", 0.1));
  EXPECT_DOUBLE_EQ(*b.param("terrain.default_friction"), 0.1);
  EXPECT_FALSE(b.set_param("terrain.default_friction", -1.0));
  EXPECT_FALSE(b.set_param("disturbance.force_std", std::nan("")));
  EXPECT_FALSE(b.set_param("controller.k0", 1.0)) << "not the back-end's";
  EXPECT_DOUBLE_EQ(*b.param("terrain.default_friction"), 0.1);
}

}  // namespace
}  // namespace panservo
