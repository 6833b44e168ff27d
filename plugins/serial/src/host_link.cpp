#include "panservo/serial/host_link.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "panservo/serial/convert.hpp"
#include "panservo/serial/params_wire.hpp"

namespace panservo::serial {

namespace {

std::string fmt_ms(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0f ms", s * 1e3);
  return b;
}

bool within(double v, double limit) {
  return std::abs(v) <= limit;  // false for NaN
}

bool within(const std::array<float, 3>& v, double limit) {
  return within(v[0], limit) && within(v[1], limit) && within(v[2], limit);
}

}  // namespace

bool plausible(const wire::MeasurementMsg& m) {
  using namespace limits;
  if ((m.flags & wire::kMeasLandmark) && !(within(m.y, kY) && within(m.ydot, kYdot))) return false;
  if ((m.flags & wire::kMeasHeading) && !(within(m.theta, kTheta) && within(m.thetadot, kThetadot)))
    return false;
  return true;
}

bool plausible(const wire::Telemetry& m) {
  using namespace limits;
  wire::MeasurementMsg mm;
  mm.flags = m.flags & (wire::kMeasLandmark | wire::kMeasHeading);
  mm.y = m.y;
  mm.ydot = m.ydot;
  mm.theta = m.theta;
  mm.thetadot = m.thetadot;
  if (!plausible(mm)) return false;
  if ((m.flags & wire::kTelPhi) && !(within(m.phi, kPhi) && within(m.eta, kPhi))) return false;
  return within(m.p1, kPosition) && within(m.p2, kPosition) && within(m.alpha, kAlpha) &&
         within(m.u1, kSpeed) && within(m.alphadot, kAlphadot) && within(m.v1, kMaxCommand) &&
         within(m.v3, kMaxCommand) && within(m.u2, kMaxCommand);
}

std::string describe(const HostEvent& e) {
  char b[256];
  switch (e.type) {
    case HostEventType::session:
      return "robot HELLO: protocol " + std::to_string(wire::kProtocolVersion) + ", " +
             (e.side == ControlSide::robot ? "onboard mode (the robot's controller drives)"
                                           : "host control");
    case HostEventType::refused:
      std::snprintf(b, sizeof b,
                    "the robot speaks protocol %u schema 0x%08x; this host speaks %u schema "
                    "0x%08x: refused",
                    e.version, e.schema, wire::kProtocolVersion, link_schema_hash());
      return b;
    case HostEventType::link_up:
      std::snprintf(b, sizeof b, "link up at t=%.3f s (%s in control)", e.t, to_string(e.side));
      return b;
    case HostEventType::link_lost:
      std::snprintf(b, sizeof b, "link lost at t=%.3f s: %s; ESTOP sent, reconnecting", e.t,
                    e.why.c_str());
      return b;
    case HostEventType::estop:
      return e.on ? "operator e-stop engaged" : "operator e-stop released";
    case HostEventType::params:
      std::snprintf(b, sizeof b, "PARAMS seq %u %s by the robot at t=%.3f s", e.seq,
                    e.on ? "accepted" : "rejected", e.t);
      return b;
    case HostEventType::fault:
      if (!e.on) {
        std::snprintf(b, sizeof b, "link fault over at t=%.3f s: the robot applies commands again",
                      e.t);
        return b;
      }
      std::snprintf(b, sizeof b, "LINK FAULT at t=%.3f s: %s", e.t, e.why.c_str());
      return b;
  }
  return "";
}

HostLink::HostLink(const HostLinkConfig& config, const SensorModel& sensor, FrameSink& out)
    : config_(config), sensor_(sensor), out_(out) {}

template <class M>
void HostLink::send(const M& m) {
  if (!out_.ready()) return;
  std::uint8_t buf[wire::kMaxWire];
  const std::size_t n = enc_.encode(m, buf);
  out_.write(buf, n);
}

HostEvent& HostLink::event(HostEventType type, double now) {
  HostEvent& e = events_.emplace_back();
  e.type = type;
  e.t = now - origin_;
  return e;
}

std::vector<HostEvent> HostLink::take_events() {
  std::vector<HostEvent> out;
  out.swap(events_);
  return out;
}

bool HostLink::take_sequence_reset() {
  const bool r = seq_reset_;
  seq_reset_ = false;
  return r;
}

void HostLink::hello(double now) {
  wire::Hello h;
  h.role = wire::Role::host;
  h.schema = link_schema_hash();
  send(h);
  last_hello_ = now;
}

void HostLink::opened(double now) {
  hello_ok_ = false;
  hello(now);
}

void HostLink::lose(double now, std::string_view why) {
  if (!link_up_) return;
  link_up_ = false;
  hello_ok_ = false;
  fresh_ = false;
  cmd_due_ = false;
  seq_reset_ = true;
  ++stats_.link_lost;
  // Stop the robot first, then tell.
  wire::Estop e;
  e.action = wire::EstopAction::engage;
  e.reason = wire::EstopReason::link_lost;
  send(e);
  estop_on_robot_ = true;
  event(HostEventType::link_lost, now).why = why;
}

void HostLink::receive(const wire::Frame& f, double now) {
  ++counts_.frames;
  switch (f.type) {
    case wire::MsgType::hello: {
      wire::Hello h;
      if (!decode(f, h) || h.role != wire::Role::robot) break;
      if (h.version != wire::kProtocolVersion || h.schema != link_schema_hash()) {
        hello_ok_ = false;
        ++stats_.hellos_refused;
        const std::uint64_t id = ((std::uint64_t{h.version} << 32) | h.schema) + 1;
        if (id == refused_said_) return;  // said already: a robot repeating it is not a flood
        refused_said_ = id;
        HostEvent& ev = event(HostEventType::refused, now);
        ev.version = h.version;
        ev.schema = h.schema;
        return;
      }
      refused_said_ = 0;
      const ControlSide side =
          (h.flags & wire::kHelloOnboard) ? ControlSide::robot : ControlSide::host;
      if (!hello_ok_ || side != side_) {
        event(HostEventType::session, now).side = side;
      }
      hello_ok_ = true;
      side_ = side;
      seq_reset_ = true;
      stats_.robot_period_us = h.period_us;
      if (!(h.flags & wire::kHelloReply)) hello(now);  // the robot (re)started: open its session
      return;
    }
    case wire::MsgType::measurement:
    case wire::MsgType::telemetry:
      if (!hello_ok_) return;  // not before the handshake: it may be a stranger's layout
      on_measurement(f, now);
      return;
    case wire::MsgType::heartbeat: {
      wire::Heartbeat h;
      if (!decode(f, h)) break;
      last_hb_rx_ = now;
      have_robot_hb_ = true;
      robot_hb_us_ = h.time_us;
      robot_hb_at_ = now;
      stats_.robot_estopped = (h.state & wire::kStateEstop) != 0;
      stats_.robot_watchdog = (h.state & wire::kStateWatchdog) != 0;
      if (h.echo_us != 0) {
        // NTP-style: our clock now, minus when we sent the echoed heartbeat, minus how long
        // the robot held it.
        const std::uint32_t rtt = to_us(now) - h.echo_us - h.echo_age_us;
        if (rtt < 10'000'000u) stats_.rtt_ms = rtt * 1e-3;
      }
      on_robot_state(stats_.robot_watchdog, now);
      return;
    }
    case wire::MsgType::ack: {
      wire::Ack a;
      if (!decode(f, a)) break;
      if (a.acked_type == wire::MsgType::params) {
        const auto it = std::find(params_unacked_.begin(), params_unacked_.end(), a.acked_seq);
        if (it == params_unacked_.end()) return;
        params_unacked_.erase(it);
        const bool ok = a.result == wire::AckResult::accepted;
        ++(ok ? stats_.params_acked : stats_.params_rejected);
        HostEvent& ev = event(HostEventType::params, now);
        ev.seq = a.acked_seq;
        ev.on = ok;
      }
      return;
    }
    default:
      break;
  }
  ++stats_.unknown;
}

void HostLink::on_robot_state(bool braking, double now) {
  // Commands went out over the whole interval before this heartbeat and the one before it, so
  // the robot has had time to apply one.
  const bool sending = counts_.commands > cmds_at_hb_ && cmds_at_hb_ > cmds_at_hb_before_;
  cmds_at_hb_before_ = cmds_at_hb_;
  cmds_at_hb_ = counts_.commands;
  const bool driving = link_up_ && side_ == ControlSide::host && !estop_wanted_;
  if (!driving) {
    unapplied_run_ = 0;
    stats_.commands_unapplied = false;
    return;
  }
  if (braking) {
    if (!sending || ++unapplied_run_ != config_.fault_heartbeats) return;
    stats_.commands_unapplied = true;
    ++stats_.link_faults;
    char why[200];
    std::snprintf(why, sizeof why,
                  "the robot applies none of the commands sent (its watchdog brakes: they "
                  "arrive stale or not at all; round trip %.1f ms, command expiry %.0f ms)",
                  stats_.rtt_ms, config_.command_expiry * 1e3);
    HostEvent& e = event(HostEventType::fault, now);
    e.on = true;
    e.why = why;
    return;
  }
  unapplied_run_ = 0;
  if (!stats_.commands_unapplied) return;
  stats_.commands_unapplied = false;
  event(HostEventType::fault, now).on = false;
}

template <class Msg>
std::optional<bool> HostLink::decode_checked(const wire::Frame& f, Msg& m, double now) {
  if (!decode(f, m)) {
    ++stats_.unknown;
    return std::nullopt;
  }
  if (plausible(m)) return true;
  refuse_implausible(now);
  return false;
}

void HostLink::on_measurement(const wire::Frame& f, double now) {
  if (f.type == wire::MsgType::measurement) {
    wire::MeasurementMsg m;
    const std::optional<bool> ok = decode_checked(f, m, now);
    if (!ok) return;
    if (*ok) accept(m, now);
    if (meas_.valid) {
      const Vec3 z = c_inv(sensor_, meas_.y), zd = J(sensor_, meas_.y) * meas_.ydot;
      if (z.allFinite() && zd.allFinite()) {
        state_ = {z[0],
                  z[1],
                  meas_.theta,
                  z[2],
                  zd[0] * std::cos(meas_.theta) + zd[1] * std::sin(meas_.theta),
                  zd[2]};
      }
    }
  } else {
    wire::Telemetry m;
    const std::optional<bool> ok = decode_checked(f, m, now);
    if (!ok) return;
    if (*ok) {
      wire::MeasurementMsg mm;
      mm.t_us = m.t_us;
      mm.flags = m.flags & (wire::kMeasLandmark | wire::kMeasHeading);
      mm.y = m.y;
      mm.ydot = m.ydot;
      mm.theta = m.theta;
      mm.thetadot = m.thetadot;
      accept(mm, now);
      state_ = {m.p1, m.p2, m.theta, m.alpha, m.u1, m.alphadot};
      stats_.robot_cmd = {m.v1, m.v3, m.u2, (m.flags & wire::kTelBrake) != 0};
      stats_.robot_phi = (m.flags & wire::kTelPhi) ? m.phi : std::nan("");
      stats_.robot_eta = (m.flags & wire::kTelPhi) ? m.eta : std::nan("");
    }
    stats_.robot_estopped = (m.flags & wire::kTelEstop) != 0;
  }
  if (fresh_) ++stats_.meas_superseded;
  meas_seq_ = f.seq;
  meas_arrival_ = now;
  last_meas_ = now;
  fresh_ = true;
  ++counts_.measurements;
  if (link_up_) return;
  link_up_ = true;
  event(HostEventType::link_up, now).side = side_;
  if (estop_on_robot_ && !estop_wanted_) {
    wire::Estop e;
    e.action = wire::EstopAction::release;
    e.reason = wire::EstopReason::link_lost;
    send(e);
    estop_on_robot_ = false;
  }
}

void HostLink::accept(const wire::MeasurementMsg& m, double now) {
  meas_ = from_wire(m, now - origin_);
  // What the flags do not vouch for is not passed on (a lost landmark's y may be anything).
  if (!(m.flags & wire::kMeasLandmark)) {
    meas_.y.setZero();
    meas_.ydot.setZero();
  }
  if (!(m.flags & wire::kMeasHeading)) meas_.theta = state_.theta;
}

void HostLink::refuse_implausible(double now) {
  ++stats_.meas_implausible;
  meas_ = Measurement{};  // nothing of the frame: y = ydot = 0, not valid
  meas_.t = now - origin_;
  meas_.theta = state_.theta;
}

void HostLink::poll(double now) {
  if (estop_wanted_ != estop_applied_) {
    wire::Estop e;
    e.action = estop_wanted_ ? wire::EstopAction::engage : wire::EstopAction::release;
    e.reason = wire::EstopReason::operator_request;
    send(e);
    estop_applied_ = estop_wanted_;
    estop_on_robot_ = estop_wanted_;
    event(HostEventType::estop, now).on = estop_wanted_;
  }
  while (!params_queue_.empty()) {
    params_unacked_.push_back(enc_.next_seq());
    send(params_queue_.front());
    ++stats_.params_sent;
    params_queue_.pop_front();
  }
  if (!hello_ok_ && now - last_hello_ >= config_.hello_period) hello(now);
  if (now - last_hb_tx_ >= config_.heartbeat_period) {
    wire::Heartbeat h;
    h.time_us = to_us(now);
    if (h.time_us == 0) h.time_us = 1;  // 0 means "no echo" to the peer
    if (have_robot_hb_) {
      h.echo_us = robot_hb_us_;
      h.echo_age_us = to_us(now - robot_hb_at_);
    }
    h.state = static_cast<std::uint8_t>((estop_applied_ ? wire::kStateEstop : 0) |
                                        (hello_ok_ ? wire::kStateSession : 0));
    send(h);
    last_hb_tx_ = now;
  }
  if (link_up_ && now - last_meas_ > config_.timeout)
    lose(now, "no measurement for " + fmt_ms(now - last_meas_));
}

Measurement HostLink::take() {
  fresh_ = false;
  cmd_due_ = link_up_ && side_ == ControlSide::host;
  return meas_;
}

Measurement HostLink::invalid(double now) {
  Measurement m;
  m.t = now - origin_;
  m.theta = state_.theta;
  m.valid = false;
  cmd_due_ = false;
  return m;
}

bool HostLink::command(const Command& u) {
  if (!cmd_due_) return false;
  cmd_due_ = false;
  if (!link_up_ || side_ != ControlSide::host) return false;
  Command c = u;
  // Not finite (NaN fails every comparison) or beyond the limit, which float32 also holds.
  const auto sane = [](double v) { return std::abs(v) <= limits::kMaxCommand; };
  if (estop_wanted_ || !sane(c.v1) || !sane(c.v3) || !sane(c.u2)) c = Controller::safe_command();
  send(to_wire(c, meas_seq_, config_.command_expiry));
  ++counts_.commands;
  return true;
}

void HostLink::brake() {
  if (!link_up_ || side_ != ControlSide::host) return;
  send(to_wire(Controller::safe_command(), meas_seq_, config_.command_expiry));
}

void HostLink::reset(double now, const BodyState& start) {
  origin_ = now;
  state_ = start;
  stats_ = {};
}

}  // namespace panservo::serial
