#include "panservo/core/plant.hpp"

#include <algorithm>
#include <cmath>

namespace panservo {

namespace {

BodyState axpy(const BodyState& x, double a, const BodyState& k) {
  return {x.p1 + a * k.p1,       x.p2 + a * k.p2, x.theta + a * k.theta,
          x.alpha + a * k.alpha, x.u1 + a * k.u1, x.alphadot + a * k.alphadot};
}

}  // namespace

BodyState plant_rates(const BodyState& x, const Command& u) {
  const double v1 = u.brake ? -x.u1 / kBrakeTau : u.v1;
  const double v3 = u.brake ? -x.alphadot / kBrakeTau : u.v3;
  // (p1dot, p2dot, thetadot, alphadot, u1dot, alphaddot), eqs. 1-4.
  return {x.u1 * std::cos(x.theta), x.u1 * std::sin(x.theta), u.u2, x.alphadot, v1, v3};
}

Measurement measure_state(const SensorModel& m, const BodyState& x, double t) {
  const SensorEval e = c_with_Dc(m, x.z());
  Measurement meas;
  meas.t = t;
  meas.y = e.y;
  meas.ydot = e.Dc * x.zdot();
  meas.theta = x.theta;
  meas.valid = e.visible;
  return meas;
}

IdealPlant::IdealPlant(const SensorModel& sensor, const BodyState& start)
    : sensor_(sensor), x_(start) {}

void IdealPlant::reset(const BodyState& start) {
  x_ = start;
  t_ = 0;
  dragging_ = false;
  rng_.seed(seed_);
  // The random part starts in its stationary distribution.
  ou_ = Vec2(dist_.fore_std * rng_.normal(), dist_.pan_std * rng_.normal());
  now_ = Vec2::Zero();
}

void IdealPlant::set_disturbance(const PlantDisturbance& d, std::uint64_t seed) {
  dist_ = d;
  seed_ = seed;
  reset(x_);
}

void IdealPlant::advance(double dt, const Command& u, CommandSource* stages) {
  auto cmd = [&](const BodyState& x, double t) {
    return stages ? stages->command(measure_state(sensor_, x, t)) : u;
  };
  // Disturbed only when asked, so that the undisturbed plant's arithmetic is eqs. 1-4's alone.
  const bool disturbed = dist_.active();
  if (disturbed) {
    // Ornstein-Uhlenbeck, exact over the step: held constant across its RK4 stages.
    if (dist_.fore_std > 0 || dist_.pan_std > 0) {
      const double a = std::exp(-dt / dist_.tau), b = std::sqrt(1 - a * a);
      ou_[0] = a * ou_[0] + b * dist_.fore_std * rng_.normal();
      ou_[1] = a * ou_[1] + b * dist_.pan_std * rng_.normal();
    }
    now_ = Vec2(dist_.fore, dist_.pan) + ou_;
  }
  auto rates = [&](const BodyState& x, const Command& c) {
    BodyState k = plant_rates(x, c);
    if (disturbed) {
      k.u1 += now_[0];        // u1dot = v1 + d
      k.alphadot += now_[1];  // alphaddot = v3 + w
    }
    return k;
  };
  const BodyState k1 = rates(x_, u);
  const BodyState x2 = axpy(x_, dt / 2, k1);
  const BodyState k2 = rates(x2, cmd(x2, t_ + dt / 2));
  const BodyState x3 = axpy(x_, dt / 2, k2);
  const BodyState k3 = rates(x3, cmd(x3, t_ + dt / 2));
  const BodyState x4 = axpy(x_, dt, k3);
  const BodyState k4 = rates(x4, cmd(x4, t_ + dt));
  BodyState x = axpy(x_, dt / 6, k1);
  x = axpy(x, dt / 3, k2);
  x = axpy(x, dt / 3, k3);
  x_ = axpy(x, dt / 6, k4);
  if (dragging_) {
    const double a = std::min(1.0, dt / kHandTau);
    x_.p1 += a * (hand_[0] - x_.p1);
    x_.p2 += a * (hand_[1] - x_.p2);
  }
  t_ += dt;
}

bool IdealPlant::drag_to(const Vec2* target) {
  dragging_ = target != nullptr;
  if (target) hand_ = *target;
  return true;
}

}  // namespace panservo
