// The ideal plant, eqs. 1-4: a unicycle with second-order fore-aft dynamics and a pan camera
// as a double integrator, integrated with classical RK4.
#pragma once

#include <cstdint>

#include "panservo/core/backend.hpp"
#include "panservo/core/rng.hpp"
#include "panservo/core/sensor.hpp"

namespace panservo {

// Time constant [s] with which the safe command's brake brings u1 and alphadot to zero.
inline constexpr double kBrakeTau = 0.25;

// xdot for command u (eqs. 1-4); a braking command decelerates the velocities.
BodyState plant_rates(const BodyState& x, const Command& u);

// Exact measurement of state x through the sensor map: y = c(z), ydot = Dc(z) zdot.
Measurement measure_state(const SensorModel& m, const BodyState& x, double t);

// Disturbance accelerations of the ideal plant (scene keys disturbance.fore, .pan, .fore_std,
// .pan_std, .accel_tau; docs/scenes.md): u1dot = v1 + d and alphaddot = v3 + w, with d and w
// each a constant plus an Ornstein-Uhlenbeck process of the given stationary standard
// deviation and correlation time, held over each step. All zero: the plant of eqs. 1-4.
struct PlantDisturbance {
  double fore = 0, pan = 0;          // constant [m/s^2], [rad/s^2]
  double fore_std = 0, pan_std = 0;  // random, stationary standard deviation
  double tau = 0.5;                  // correlation time of the random ones [s]

  bool active() const { return fore != 0 || pan != 0 || fore_std != 0 || pan_std != 0; }
};

class IdealPlant final : public RobotBackend {
 public:
  explicit IdealPlant(const SensorModel& sensor, const BodyState& start = {});

  const char* name() const override { return "ideal"; }
  Measurement measure() override { return measure_state(sensor_, x_, t_); }
  // RK4; the controller is evaluated at every stage through `stages` when given.
  void advance(double dt, const Command& u, CommandSource* stages) override;
  BodyState state() const override { return x_; }
  double time() const override { return t_; }
  void reset(const BodyState& start) override;
  // The disturbance and the seed of its random part; applies from the next reset.
  void set_disturbance(const PlantDisturbance& d, std::uint64_t seed);
  // Its random disturbance parts are the only thing the seed changes.
  bool seeded() const override { return dist_.fore_std != 0 || dist_.pan_std != 0; }
  // The disturbance accelerations (d, w) acting over the last step.
  Vec2 last_disturbance() const { return now_; }
  // The model has no contact forces, so a hand moves the position itself: p relaxes towards
  // the target with time constant kHandTau while the speeds are kept.
  bool drag_to(const Vec2* target) override;

  static constexpr double kHandTau = 0.3;  // [s]

 private:
  SensorModel sensor_;
  BodyState x_;
  double t_ = 0;
  bool dragging_ = false;
  Vec2 hand_ = Vec2::Zero();
  PlantDisturbance dist_;
  std::uint64_t seed_ = 0;
  PortableRng rng_;
  Vec2 ou_ = Vec2::Zero();   // the random part
  Vec2 now_ = Vec2::Zero();  // constant + random, held over a step
};

}  // namespace panservo
