#include "panservo/robot/robot.hpp"

#include <cmath>

#include "panservo/core/sensor.hpp"
#include "panservo/serial/params_wire.hpp"

namespace panservo::robot {

namespace {

// estimate_upsilon2 of the default scene's sensor and nf (checked against it by the suite).
constexpr double kDefaultUpsilon2 = 0x1.a745fddadb6a9p+11;  // 3386.1872381482576

bool positive(double v) {
  return std::isfinite(v) && v > 0;
}

bool finite(const Command& c) {
  return std::isfinite(c.v1) && std::isfinite(c.v3) && std::isfinite(c.u2);
}

}  // namespace

RobotConfig RobotConfig::defaults() noexcept {
  RobotConfig c;
  c.sensor = SensorModel::from_degrees(1.0, 45.0);
  c.nf.z_goal = Vec3(0.0, -2.0, 0.0);
  c.controller.gains.k1 = 3.0;
  c.controller.gains.eps_angle = 0.03;
  c.upsilon2 = kDefaultUpsilon2;
  return c;
}

const char* config_error(const RobotConfig& c) noexcept {
  const serial::RobotLinkConfig& l = c.link;
  if (!positive(l.period)) return "link.period must be positive";
  if (!positive(l.watchdog)) return "link.watchdog must be positive";
  if (!positive(l.heartbeat_period)) return "link.heartbeat_period must be positive";
  if (!positive(l.hello_period)) return "link.hello_period must be positive";
  if (!positive(l.session_timeout)) return "link.session_timeout must be positive";
  if (l.telemetry_every < 1) return "link.telemetry_every must be at least 1";
  if (!positive(c.sensor.h) || !positive(c.sensor.tan_half_fov))
    return "sensor: h and tan_half_fov must be positive";
  if (!positive(c.nf.eps) || !positive(c.nf.alpha_weight) || !(c.nf.k >= 1) ||
      !c.nf.z_goal.allFinite())
    return "nf: eps and alpha_weight must be positive, k >= 1, the goal finite";
  if (!in_visible_set(c.sensor, c.nf.z_goal)) return "nf: the goal must lie in V";
  if (!positive(c.upsilon2)) return "upsilon2 must be positive";
  if (!serial::params_valid(serial::to_wire(c.controller)))
    return "controller: a gain or mode outside its range (panservo params)";
  return nullptr;
}

void Robot::Sink::write(const std::uint8_t* data, std::size_t n) {
  if (!t_.write(data, n)) ++s_.write_failures;
}

Robot::Robot(const RobotConfig& config, Transport& transport, Clock& clock, Hardware& hw) noexcept
    : transport_(transport),
      clock_(clock),
      hw_(hw),
      error_(config_error(config)),
      sink_(transport, stats_),
      controller_(config.sensor, config.nf, config.controller, config.upsilon2),
      link_(config.link, sink_, &controller_) {}

void Robot::receive(double now) noexcept {
  std::uint8_t buf[64];
  for (int i = 0; i < 64; ++i) {  // at most 4 KB a call: a flooded line cannot stall the loop
    const long n = transport_.read(buf, sizeof buf);
    if (n < 0) ++stats_.transport_failures;
    if (n <= 0) return;
    link_.receive(buf, static_cast<std::size_t>(n), now);
    if (static_cast<std::size_t>(n) < sizeof buf) return;
  }
}

Command Robot::apply(const Command& c) noexcept {
  const bool estop = link_.estopped();
  if (estop != estop_out_) {
    estop_out_ = estop;
    hw_.estop(estop);
  }
  // The controller never gives a non-finite command; the check keeps it so for any PARAMS.
  applied_ = finite(c) ? c : Controller::safe_command();
  hw_.apply(applied_);
  return applied_;
}

Command Robot::step() noexcept {
  if (error_) return apply(Controller::safe_command());
  ++stats_.steps;
  const double now = clock_.now();
  receive(now);
  Sensors s;
  const bool got = hw_.read(s);
  if (!got) ++stats_.read_failures;
  meas_ = Measurement{};
  meas_.t = now;
  for (int i = 0; i < 3; ++i) {
    meas_.y[i] = s.y[i];
    meas_.ydot[i] = s.ydot[i];
  }
  meas_.theta = s.theta;
  meas_.valid = got && s.landmark && s.heading;
  // The state the robot knows: z = c^-1(y) (eq. 16) for position and pan, the rest measured.
  if (meas_.valid && in_image_simplex(meas_.y)) {
    const Vec3 z = c_inv(controller_.sensor(), meas_.y);
    estimate_.p1 = z[0];
    estimate_.p2 = z[1];
    estimate_.alpha = z[2];
  }
  estimate_.theta = s.theta;
  estimate_.u1 = s.u1;
  estimate_.alphadot = s.alphadot;
  const Command c = link_.control(meas_, got && s.heading ? s.thetadot : 0.0, estimate_, now);
  link_.poll(now);
  events_ |= link_.take_events();
  return apply(c);
}

Command Robot::service() noexcept {
  if (error_) return apply(Controller::safe_command());
  const double now = clock_.now();
  receive(now);
  const Command c = link_.command(now);
  link_.poll(now);
  events_ |= link_.take_events();
  return apply(c);
}

unsigned Robot::take_events() noexcept {
  events_ |= link_.take_events();
  const unsigned e = events_;
  events_ = 0;
  return e;
}

}  // namespace panservo::robot
