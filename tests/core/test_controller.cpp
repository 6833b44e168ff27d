// The controller: docs/model.md reference outputs, the lifted angle, robustness, no allocation.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <vector>

#include "panservo/core/controller.hpp"
#include "panservo/core/plant.hpp"
#include "panservo/core/runner.hpp"
#include "util.hpp"

// Counts heap allocations while `g_counting` is set (the no-allocation test).
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace panservo {
namespace {

using test::reference_nf;
using test::unit_sensor;

Controller reference_controller(Orientation o, GraphError g) {
  ControllerConfig cfg;
  cfg.gains = {3.0, 2.0, 0.05, 1.0, 2.0};
  cfg.orientation = o;
  cfg.graph_error = g;
  return Controller(unit_sensor(), reference_nf(), cfg, 1.0);
}

TEST(Controller, ReferenceOutputs) {
  struct Row {
    Orientation o;
    GraphError g;
    double v1, v3, u2;
  };
  const Row rows[] = {
      {Orientation::smooth, GraphError::feedforward, 0.3098443487, -0.1838110278, 2.329226101},
      {Orientation::smooth, GraphError::pd, -0.3294148245, 0.0003616232486, 2.329226101},
      {Orientation::nonsmooth, GraphError::feedforward, 0.3098443487, -0.1838110278, 2.095311297},
      {Orientation::nonsmooth, GraphError::pd, -0.3294148245, 0.0003616232486, 2.095311297},
  };
  const Vec3 z(0.5, -3, 0.2), zdot(0.1, 0.3, -0.05);
  for (const Row& r : rows) {
    const ControllerOutput o = reference_controller(r.o, r.g).evaluate_task(z, zdot, 1.2);
    ASSERT_EQ(o.status, Status::ok);
    // docs/model.md gives 10 significant digits: 1e-9 relative.
    EXPECT_NEAR(o.cmd.v1, r.v1, 1e-9 * std::abs(r.v1));
    EXPECT_NEAR(o.cmd.v3, r.v3, 1e-9 * std::abs(r.v3));
    EXPECT_NEAR(o.cmd.u2, r.u2, 1e-9 * std::abs(r.u2));
    EXPECT_NEAR(o.theta_r, -0.7732113379, 1e-9);
    EXPECT_FALSE(o.cmd.brake);
  }
}

TEST(Controller, MeasurementPathEqualsTaskPath) {
  const Controller ctl = reference_controller(Orientation::smooth, GraphError::feedforward);
  const SensorModel m = unit_sensor();
  BodyState x{0.5, -3, 1.2, 0.2, 0.3, -0.05};
  const ControllerOutput a = ctl.evaluate(measure_state(m, x, 0));
  const ControllerOutput b = ctl.evaluate_task(x.z(), x.zdot(), x.theta);
  EXPECT_LT(
      std::abs(a.cmd.v1 - b.cmd.v1) + std::abs(a.cmd.v3 - b.cmd.v3) + std::abs(a.cmd.u2 - b.cmd.u2),
      1e-9);
}

TEST(Controller, LiftedAngleFollowsTheNearestBranch) {
  Controller ctl = reference_controller(Orientation::smooth, GraphError::feedforward);
  // At p1 = 0.5 on the goal's slice, Pf points left and f2 changes sign near p2 = -2.045.
  const Vec3 zdot = Vec3::Zero();
  ControllerOutput o = ctl.evaluate_task({0.5, -2.1, 0}, zdot, 0);
  const double first = o.angle_Pf;
  EXPECT_GT(std::abs(first), 2.5);
  ctl.commit(o);
  // Crossing the negative x direction: the lifted angle keeps going past pi, atan2 jumps.
  o = ctl.evaluate_task({0.5, -2.0, 0}, zdot, 0);
  EXPECT_LT(std::abs(o.angle_Pf - first), 1.0);
  ControllerConfig cfg = ctl.config();
  cfg.angle = AngleMode::atan2;
  Controller literal(unit_sensor(), reference_nf(), cfg, 1.0);
  const ControllerOutput a = literal.evaluate_task({0.5, -2.1, 0}, zdot, 0);
  const ControllerOutput b = literal.evaluate_task({0.5, -2.0, 0}, zdot, 0);
  EXPECT_GT(std::abs(a.angle_Pf - b.angle_Pf), 5.0);
  // Reset starts again in (-pi, pi].
  ctl.reset();
  o = ctl.evaluate_task({0.5, -2.1, 0}, zdot, 0);
  EXPECT_LE(std::abs(o.angle_Pf), kPi);
}

TEST(Controller, AlwaysFiniteOnAMillionRandomMeasurements) {
  Controller ctl = reference_controller(Orientation::smooth, GraphError::feedforward);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.5, 1.5), big(-1e6, 1e6), kind(0, 1);
  const double specials[] = {std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(),
                             0.0,
                             1.0,
                             -1.0,
                             1e308};
  auto value = [&](double scale) {
    const double k = kind(rng);
    if (k < 0.05) return specials[rng() % 7];
    if (k < 0.1) return big(rng);
    return u(rng) * scale;
  };
  long counts[4] = {0, 0, 0, 0};
  for (int n = 0; n < 1000000; ++n) {
    Measurement m;
    m.valid = kind(rng) < 0.95;
    m.y = {value(1), value(1), value(1)};
    if (kind(rng) < 0.5) std::sort(m.y.data(), m.y.data() + 3);  // often inside I
    m.ydot = {value(3), value(3), value(3)};
    m.theta = value(10);
    const ControllerOutput o = ctl.evaluate(m);
    ASSERT_TRUE(std::isfinite(o.cmd.v1) && std::isfinite(o.cmd.v3) && std::isfinite(o.cmd.u2))
        << m.y.transpose() << " " << m.ydot.transpose() << " " << m.theta;
    ++counts[static_cast<int>(o.status)];
    if (o.status != Status::ok) {
      ASSERT_TRUE(o.cmd.brake);
      ASSERT_EQ(o.cmd.v1, 0.0);
      ASSERT_EQ(o.cmd.v3, 0.0);
      ASSERT_EQ(o.cmd.u2, 0.0);
    } else {
      ASSERT_TRUE(m.valid && in_image_simplex(m.y));
      ctl.commit(o);
    }
    if (!m.valid) {
      ASSERT_EQ(o.status, Status::invalid_measurement);
    }
  }
  // Every path was exercised.
  for (long c : counts) EXPECT_GT(c, 1000);
}

TEST(Controller, NoHeapAllocationInAControlTick) {
  const SensorModel m = unit_sensor();
  Controller ctl(m, reference_nf(), ControllerConfig{}, estimate_upsilon2(m, reference_nf()));
  IdealPlant plant(m, {0.8, -3.5, 1.5708, 0.25, 0, 0});
  Trace trace(64);
  Runner runner(plant, ctl, 0.002, 5);
  runner.add_sink(&trace);
  runner.step();  // warm-up
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 2000; ++i) runner.step();
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(trace.size(), 64u);
}

}  // namespace
}  // namespace panservo

namespace panservo {
namespace {

// A back-end with more columns than a sample holds: the runner keeps the first kMaxExtra and
// writes nothing past the sample (the run's statistics, next in the runner, stay as counted).
class WideBackend final : public RobotBackend {
 public:
  explicit WideBackend(const SensorModel& m) : plant_(m, {0.8, -3.5, 1.5708, 0.25, 0, 0}) {}
  const char* name() const override { return "wide"; }
  Measurement measure() override { return plant_.measure(); }
  void advance(double dt, const Command& u, CommandSource* s) override { plant_.advance(dt, u, s); }
  BodyState state() const override { return plant_.state(); }
  double time() const override { return plant_.time(); }
  void reset(const BodyState& x) override { plant_.reset(x); }
  int extra_count() const override { return kMaxExtra + 8; }
  void extras(double* out) const override {
    for (int i = 0; i < extra_count(); ++i) out[i] = i;
  }

 private:
  IdealPlant plant_;
};

TEST(Runner, KeepsAtMostKMaxExtraColumns) {
  const SensorModel m = unit_sensor();
  Controller ctl(m, reference_nf(), ControllerConfig{}, estimate_upsilon2(m, reference_nf()));
  WideBackend wide(m);
  Runner runner(wide, ctl, 0.002, 1);
  for (int i = 0; i < 3; ++i) runner.step();
  const Sample& s = runner.last();
  for (int i = 0; i < kMaxExtra; ++i) EXPECT_EQ(s.extra[i], i);
  EXPECT_EQ(runner.stats().ticks, 3);
  EXPECT_EQ(runner.stats().invalid_ticks, 0);
  EXPECT_EQ(runner.stats().landmark_lost, 0);
  EXPECT_GT(runner.stats().max_phi, 0.1);
  EXPECT_LT(runner.stats().max_phi, 1.0);
}

// The GUI's shove on the ideal plant: the position relaxes towards the hand, speeds are kept.
TEST(IdealPlant, AHandPullsThePositionAndLetsGo) {
  IdealPlant plant(unit_sensor(), {0.8, -3.5, 0.0, 0.25, 0.0, 0.0});
  const Vec2 hand(1.3, -3.5);
  ASSERT_TRUE(plant.drag_to(&hand));
  const Command none{0, 0, 0, false};
  for (int i = 0; i < 500; ++i) plant.advance(0.002, none, nullptr);  // 1 s = 3.3 tau
  EXPECT_NEAR(plant.state().p1, 1.3, 0.5 * std::exp(-1.0 / IdealPlant::kHandTau) + 1e-3);
  EXPECT_GT(plant.state().p1, 1.25);
  ASSERT_TRUE(plant.drag_to(nullptr));
  const double p1 = plant.state().p1;
  plant.advance(0.002, none, nullptr);
  EXPECT_DOUBLE_EQ(plant.state().p1, p1);  // at rest, let go: stays
}

// The ideal plant's disturbance accelerations (u1dot = v1 + d, alphaddot = v3 + w): a constant
// one integrates exactly; the random one is the same sequence from the same seed and reset, has
// its stationary spread, and all zero leaves the plant of eqs. 1-4 to the bit.
TEST(IdealPlant, DisturbanceAccelerationsAddToTheActuatedDynamics) {
  const BodyState start{0.8, -3.5, 0.3, 0.25, 0.1, -0.2};
  const Command none{0, 0, 0, false};
  IdealPlant plant(unit_sensor(), start);
  PlantDisturbance d;
  d.fore = 0.5;
  d.pan = -0.25;
  plant.set_disturbance(d, 0);
  for (int i = 0; i < 500; ++i) plant.advance(0.002, none, nullptr);
  EXPECT_NEAR(plant.state().u1, 0.1 + 0.5 * 1.0, 1e-12);
  EXPECT_NEAR(plant.state().alphadot, -0.2 - 0.25 * 1.0, 1e-12);
  EXPECT_NEAR(plant.state().alpha, 0.25 - 0.2 - 0.125, 1e-12);  // alpha0 + w0 t + w t^2 / 2
  EXPECT_EQ(plant.last_disturbance(), Vec2(0.5, -0.25));

  // Zero everywhere: the same bits as a plant never given one.
  IdealPlant a(unit_sensor(), start), b(unit_sensor(), start);
  b.set_disturbance(PlantDisturbance{}, 7);
  const Command u{0.3, -0.1, 0.2, false};
  for (int i = 0; i < 200; ++i) {
    a.advance(0.002, u, nullptr);
    b.advance(0.002, u, nullptr);
  }
  const BodyState xa = a.state(), xb = b.state();
  EXPECT_EQ(std::memcmp(&xa, &xb, sizeof(BodyState)), 0);

  // Random: reproducible from the seed, through reset; its spread is fore_std.
  PlantDisturbance r;
  r.fore_std = 2.0;
  r.tau = 0.05;
  const auto sequence = [&](std::uint64_t seed) {
    IdealPlant p(unit_sensor(), start);
    p.set_disturbance(r, seed);
    p.reset(start);
    std::vector<double> out;
    for (int i = 0; i < 20000; ++i) {
      p.advance(0.002, none, nullptr);
      out.push_back(p.last_disturbance()[0]);
    }
    return out;
  };
  const std::vector<double> s1 = sequence(3), s2 = sequence(3), s3 = sequence(4);
  EXPECT_EQ(s1, s2);
  EXPECT_NE(s1, s3);
  double sum = 0, sq = 0;
  for (double v : s1) {
    sum += v;
    sq += v * v;
  }
  const double n = static_cast<double>(s1.size()), mean = sum / n;
  // 40 s of a process with 0.05 s correlation: about 400 independent stretches.
  EXPECT_NEAR(std::sqrt(sq / n - mean * mean), 2.0, 0.3);
  EXPECT_NEAR(mean, 0.0, 0.4);
}

}  // namespace
}  // namespace panservo
