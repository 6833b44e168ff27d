// The ideal plant, eqs. 1-4: a unicycle with second-order fore-aft dynamics and a pan camera
// as a double integrator, integrated with classical RK4.
#pragma once

#include "panservo/core/backend.hpp"
#include "panservo/core/sensor.hpp"

namespace panservo {

// Time constant [s] with which the safe command's brake brings u1 and alphadot to zero.
inline constexpr double kBrakeTau = 0.25;

// xdot for command u (eqs. 1-4); a braking command decelerates the velocities.
BodyState plant_rates(const BodyState& x, const Command& u);

// Exact measurement of state x through the sensor map: y = c(z), ydot = Dc(z) zdot.
Measurement measure_state(const SensorModel& m, const BodyState& x, double t);

class IdealPlant final : public RobotBackend {
 public:
  explicit IdealPlant(const SensorModel& sensor, const BodyState& start = {});

  const char* name() const override { return "ideal"; }
  Measurement measure() override { return measure_state(sensor_, x_, t_); }
  // RK4; the controller is evaluated at every stage through `stages` when given.
  void advance(double dt, const Command& u, CommandSource* stages) override;
  BodyState state() const override { return x_; }
  double time() const override { return t_; }
  void reset(const BodyState& start) override {
    x_ = start;
    t_ = 0;
    dragging_ = false;
  }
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
};

}  // namespace panservo
