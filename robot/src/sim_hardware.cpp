#include "panservo/robot/sim_hardware.hpp"

namespace panservo::robot {

SimHardware::SimHardware(Clock& clock, const SensorModel& sensor, const BodyState& start,
                         double dt) noexcept
    : clock_(clock), plant_(sensor, start), dt_(dt) {}

void SimHardware::advance() noexcept {
  const double now = clock_.now();
  if (!started_) {
    started_ = true;
    t0_ = now;
  }
  // A clock that jumped far ahead (the program was suspended) does not make the plant race.
  if (now - time() > 0.25) t0_ = now - plant_.time();
  while (time() + dt_ <= now) plant_.advance(dt_, cmd_, nullptr);
}

bool SimHardware::read(Sensors& s) noexcept {
  advance();
  const Measurement m = plant_.measure();
  const BodyState x = plant_.state();
  for (int i = 0; i < 3; ++i) {
    s.y[i] = m.y[i];
    s.ydot[i] = m.ydot[i];
  }
  s.landmark = m.valid;
  s.theta = x.theta;
  s.thetadot = plant_rates(x, cmd_).theta;  // the gyro's rate
  s.heading = true;
  s.u1 = x.u1;
  s.alphadot = x.alphadot;
  return true;
}

void SimHardware::apply(const Command& c) noexcept {
  advance();
  cmd_ = c;
}

}  // namespace panservo::robot
