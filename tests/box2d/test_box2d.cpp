// The Box2D back-end (docs/box2d.md) on its scenes: real Box2D, real controller.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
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

std::string slurp_scene(const std::string& name) {
  std::ifstream in(scene_path(name));
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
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

// The largest distance a slab's centroid moved from its start over a run of `s`.
double largest_sheet_move(const Scene& s) {
  Session run(s);
  run.run_to_end();
  const RobotBackend& b = run.backend();
  double moved = 0;
  for (int i = 0; i < b.movable_count(); ++i)
    moved = std::max(moved, slab_moved(s.terrain.slabs[static_cast<std::size_t>(i)],
                                       b.movable_start(i), b.movable_pose(i)));
  return moved;
}

// The paper's test (b): layered sheets whose inter-layer friction is far below the robot's
// need. With the tripod gait and no injected force the sheets shift under its feet by tens of
// cm; the smooth gait's steady force moves them far less.
TEST(Box2d, ShiftingSheetsMoveUnderTheTripodGait) {
  const Scene s = scene("shifting.toml");
  ASSERT_EQ(s.terrain.slabs.size(), 8u);
  const RunSummary r = run_scene(s);
  EXPECT_GT(r.ticks_on_slab, 50);  // it does walk on them
  EXPECT_TRUE(r.finite);
  const double tripod = largest_sheet_move(s);
  const double smooth = largest_sheet_move(scene("shifting.toml", {"robot.gait=smooth"}));
  EXPECT_GE(tripod, 0.2) << "tripod gait: the sheets moved " << tripod << " m";
  std::printf("largest sheet move: tripod %.3f m, smooth %.3f m\n", tripod, smooth);
}

// "Even at constant speed": the robot cruises straight at 0.4 m/s over a loose sheet with no
// command. The smooth gait pushes the sheet with nothing; each tripod stance makes it slide.
TEST(Box2d, TripodStancesSlideASheetAtConstantSpeed) {
  const auto travel = [](Gait g) {
    Box2dBackend b = backend_for("good-traction.toml", [&](Box2dConfig& c) {
      c.robot.gait.kind = g;
      c.start = {0.0, -4.0, kPi / 2, 0.0, 0.4, 0.0};
      c.terrain.slabs = {{{{-1, -4.6}, {1, -4.6}, {1, -2.4}, {-1, -2.4}}, 0.6, 0.02, 3.0}};
    });
    double path = 0;
    Vec3 last = b.movable_pose(0);
    for (int k = 0; k < 300; ++k) {  // 3 s, on the sheet the whole time
      b.advance(0.01, {0, 0, 0, false}, nullptr);
      path += (b.movable_pose(0) - last).head<2>().norm();
      last = b.movable_pose(0);
    }
    return path;
  };
  const double smooth = travel(Gait::smooth), tripod = travel(Gait::tripod);
  std::printf("sheet's path in 3 s at 0.4 m/s: smooth %.4f m, tripod %.4f m\n", smooth, tripod);
  EXPECT_LT(smooth, 0.005);
  EXPECT_GT(tripod, 0.05);
}

// On firm ground the tripod gait's stance forces average out: its path stays within a few cm
// of the smooth gait's (each point of one within 5 cm of the other), and both end near the
// goal.
TEST(Box2d, TripodGaitKeepsTheSmoothPathOnFirmGround) {
  const auto path = [](const std::vector<std::string>& ov) {
    Session s(scene("good-traction.toml", ov));
    std::vector<Vec2> p;
    for (std::int64_t k = 0; k < s.total_ticks(); ++k) {
      s.runner().step();
      const BodyState x = s.backend().state();
      p.emplace_back(x.p1, x.p2);
    }
    return p;
  };
  const std::vector<Vec2> smooth = path({}), tripod = path({"robot.gait=tripod"});
  const auto farthest = [](const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
    double worst = 0;
    for (const Vec2& p : a) {
      double near = 1e300;
      for (const Vec2& q : b) near = std::min(near, (p - q).norm());
      worst = std::max(worst, near);
    }
    return worst;
  };
  const double d = std::max(farthest(tripod, smooth), farthest(smooth, tripod));
  std::printf("tripod vs smooth path on firm ground: %.4f m apart at most, ends %.4f m apart\n", d,
              (tripod.back() - smooth.back()).norm());
  EXPECT_LT(d, 0.05);
  EXPECT_LT((tripod.back() - smooth.back()).norm(), 0.03);
}

// Sheets in layers: each held by its own friction to what it lies on. A loose top sheet on a
// firm bottom one slides alone; a firm top sheet on a loose bottom one carries the bottom
// with it (the stack moves as one).
TEST(Box2d, StackedSheetsSlideOnWhatTheyLieOn) {
  const std::string sheets =
      "[[terrain.slab]]\npolygon = [[-1.5, -4.5], [2.5, -4.5], [2.5, -2.5], [-1.5, -2.5]]\n"
      "mass = 4\nground_friction = %g\n"
      "[[terrain.slab]]\npolygon = [[-1.0, -4.2], [2.0, -4.2], [2.0, -2.8], [-1.0, -2.8]]\n"
      "mass = 2\nground_friction = %g\non = 0\n";
  const auto moves = [&](double bottom, double top) {
    char text[1024];
    std::snprintf(text, sizeof text, sheets.c_str(), bottom, top);
    const std::string base =
        slurp_scene("good-traction.toml") + "\n[robot]\ngait = \"tripod\"\n" + text;
    const Scene s = parse_scene(base, "<stack>", {});
    Session run(s);
    run.run_to_end();
    return std::pair(run.backend().movable_pose(0).head<2>().norm(),
                     run.backend().movable_pose(1).head<2>().norm());
  };
  const auto [b1, t1] = moves(1.0, 0.01);
  EXPECT_LT(b1, 0.01) << "a firm bottom sheet moved " << b1;
  EXPECT_GT(t1, 0.05) << "a loose top sheet moved only " << t1;
  const auto [b2, t2] = moves(0.01, 1.0);
  EXPECT_GT(b2, 0.05) << "a loose bottom sheet moved only " << b2;
  EXPECT_NEAR(b2, t2, 0.02) << "a firm top sheet slid on its support";
}

// Where each sheet starts: terrain.slab_jitter moves each stack by up to that, per seed.
TEST(Box2d, SlabJitterPlacesStacksPerSeed) {
  const auto starts = [](int seed) {
    Session run(scene("shifting.toml", {"sim.seed=" + std::to_string(seed)}));
    std::vector<Vec3> v;
    for (int i = 0; i < run.backend().movable_count(); ++i)
      v.push_back(run.backend().movable_start(i));
    return v;
  };
  const std::vector<Vec3> a = starts(1), b = starts(1), c = starts(2);
  ASSERT_EQ(a.size(), 8u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_LE(a[i].head<2>().cwiseAbs().maxCoeff(), 0.1 + 1e-12);
    if (i >= 4) {
      EXPECT_EQ(a[i], a[i - 4]) << "a top sheet moves with its bottom sheet";
    }
  }
}

// Whether the seed changes a run: nothing random on good traction; the tripod's phase, the
// jitter, a random force or noise make it so.
TEST(Box2d, SeededOnlyWhenSomethingIsRandom) {
  EXPECT_FALSE(Session(scene("good-traction.toml")).backend().seeded());
  EXPECT_TRUE(Session(scene("good-traction.toml", {"robot.gait=tripod"})).backend().seeded());
  EXPECT_TRUE(Session(scene("good-traction.toml", {"disturbance.force_std=1"})).backend().seeded());
  EXPECT_TRUE(Session(scene("good-traction.toml", {"sensor.noise=0.001"})).backend().seeded());
  EXPECT_TRUE(Session(scene("shifting.toml", {"robot.gait=smooth"})).backend().seeded());
  // The ideal plant: only its random disturbance parts.
  EXPECT_FALSE(Session(scene("good-traction.toml"), "ideal").backend().seeded());
  EXPECT_FALSE(
      Session(scene("good-traction.toml", {"disturbance.fore=0.1"}), "ideal").backend().seeded());
  EXPECT_TRUE(Session(scene("good-traction.toml", {"disturbance.fore_std=0.1"}), "ideal")
                  .backend()
                  .seeded());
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
    c.camera.frames.rate_hz = 1000;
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
    c.camera.frames.rate_hz = 30;
    c.camera.frames.latency = 0.05;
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
    c.camera.frames.rate_hz = 100;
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
      backend_for("good-traction.toml", [](Box2dConfig& c) { c.camera.frames.rate_hz = 1000; });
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
  EXPECT_LT((b.movable_pose(0) - b.movable_start(0)).norm(), 1e-6);  // Box2D's floats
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
