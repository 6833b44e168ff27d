#include "panservo/serial/robot_link.hpp"

#include <algorithm>

#include "panservo/serial/convert.hpp"
#include "panservo/serial/params_wire.hpp"

namespace panservo::serial {

RobotLink::RobotLink(const RobotLinkConfig& config, ByteSink& out, Controller* controller)
    : config_(config), out_(out), controller_(controller) {
  if (controller_) params_ = controller_->config();
  if (!controller_) config_.onboard = false;
}

const RobotLinkStats& RobotLink::stats() const {
  stats_.parser = parser_.stats();
  return stats_;
}

template <class M>
void RobotLink::send(const M& m) {
  std::uint8_t buf[wire::kMaxWire];
  const std::size_t n = enc_.encode(m, buf);
  out_.write(buf, n);
}

void RobotLink::send_hello(double now, bool reply) {
  wire::Hello h;
  h.role = wire::Role::robot;
  h.schema = link_schema_hash();
  h.flags = static_cast<std::uint8_t>((config_.onboard ? wire::kHelloOnboard : 0) |
                                      (reply ? wire::kHelloReply : 0));
  h.period_us = to_us(config_.period * (config_.onboard ? config_.telemetry_every : 1));
  send(h);
  last_hello_ = now;
}

void RobotLink::receive(const std::uint8_t* data, std::size_t n, double now) {
  for (std::size_t i = 0; i < n; ++i)
    if (parser_.push(data[i])) handle(parser_.frame(), now);
}

void RobotLink::handle(const wire::Frame& f, double now) {
  last_rx_ = now;
  switch (f.type) {
    case wire::MsgType::hello: {
      wire::Hello h;
      if (!decode(f, h) || h.role != wire::Role::host) break;
      if (h.version != wire::kProtocolVersion || h.schema != link_schema_hash()) {
        events_ |= static_cast<unsigned>(RobotEvent::schema_mismatch);
        session_ = false;
        return;
      }
      if (!session_) events_ |= static_cast<unsigned>(RobotEvent::session_opened);
      session_ = true;
      parser_.reset_sequence();
      have_host_hb_ = false;
      send_hello(now, true);  // the answer that completes the handshake
      return;
    }
    case wire::MsgType::command: {
      wire::CommandMsg c;
      if (!decode(f, c)) break;
      // Fresh only if it answers one of the last MEASUREMENTs, sent within the watchdog.
      double sent = -1;
      for (int i = 0; i < sent_n_; ++i) {
        const int k = (sent_head_ - 1 - i + kRecent) % kRecent;
        if (sent_seq_[k] == c.meas_seq) {
          sent = sent_at_[k];
          break;
        }
      }
      if (!session_ || config_.onboard || sent < 0 || now - sent > config_.watchdog) {
        ++stats_.stale_commands;
        return;
      }
      ++stats_.commands;
      stats_.command_latency = now - sent;
      cmd_ = from_wire(c);
      have_cmd_ = true;
      cmd_at_ = now;
      const double expiry = c.expiry_ms ? c.expiry_ms * 1e-3 : config_.watchdog;
      cmd_until_ = now + std::min(expiry, config_.watchdog);
      watchdog_ = false;
      return;
    }
    case wire::MsgType::heartbeat: {
      wire::Heartbeat h;
      if (!decode(f, h)) break;
      have_host_hb_ = true;
      host_hb_us_ = h.time_us;
      host_hb_at_ = now;
      return;
    }
    case wire::MsgType::estop: {
      wire::Estop e;
      if (!decode(f, e)) break;
      wire::Ack a;
      a.acked_seq = f.seq;
      a.acked_type = wire::MsgType::estop;
      if (e.action == wire::EstopAction::engage) {
        // Obeyed whatever the session state: stopping is always allowed.
        if (!estop_) events_ |= static_cast<unsigned>(RobotEvent::estop_engaged);
        estop_ = true;
        estop_reason_ = e.reason;
        ++stats_.estops;
      } else if (session_) {
        if (estop_) events_ |= static_cast<unsigned>(RobotEvent::estop_released);
        estop_ = false;
      } else {
        a.result = wire::AckResult::rejected;
      }
      send(a);
      return;
    }
    case wire::MsgType::params: {
      wire::Params p = params_message();
      if (!decode(f, p)) break;
      wire::Ack a;
      a.acked_seq = f.seq;
      a.acked_type = wire::MsgType::params;
      if (params_valid(p)) {
        params_ = from_wire(p, params_);
        if (controller_) controller_->set_config(params_);
        ++stats_.params_accepted;
        events_ |= static_cast<unsigned>(RobotEvent::params);
      } else {
        a.result = wire::AckResult::rejected;
        ++stats_.params_rejected;
      }
      send(a);
      return;
    }
    default:
      break;
  }
  ++stats_.unknown;
}

Command RobotLink::control(const Measurement& m, double thetadot, const BodyState& estimate,
                           double now) {
  if (!config_.onboard) {
    const std::uint16_t seq = enc_.next_seq();
    send(to_wire(m, thetadot));
    sent_seq_[sent_head_] = seq;
    sent_at_[sent_head_] = now;
    sent_head_ = (sent_head_ + 1) % kRecent;
    sent_n_ = std::min(sent_n_ + 1, kRecent);
    ++stats_.measurements;
    return command(now);
  }
  onboard_out_ = controller_->evaluate(m);
  controller_->commit(onboard_out_);
  onboard_cmd_ = onboard_out_.cmd;
  const Command applied = command(now);
  if (tick_++ % std::max(1, config_.telemetry_every) == 0) {
    wire::Telemetry t;
    const wire::MeasurementMsg mw = to_wire(m, thetadot);
    t.t_us = mw.t_us;
    t.flags = mw.flags;
    if (applied.brake) t.flags |= wire::kTelBrake;
    if (estop_) t.flags |= wire::kTelEstop;
    if (onboard_out_.status == Status::ok) t.flags |= wire::kTelPhi;
    t.status = static_cast<std::uint8_t>(onboard_out_.status);
    t.y = mw.y;
    t.ydot = mw.ydot;
    t.theta = mw.theta;
    t.thetadot = mw.thetadot;
    t.p1 = static_cast<float>(estimate.p1);
    t.p2 = static_cast<float>(estimate.p2);
    t.alpha = static_cast<float>(estimate.alpha);
    t.u1 = static_cast<float>(estimate.u1);
    t.alphadot = static_cast<float>(estimate.alphadot);
    t.v1 = static_cast<float>(applied.v1);
    t.v3 = static_cast<float>(applied.v3);
    t.u2 = static_cast<float>(applied.u2);
    t.phi = static_cast<float>(onboard_out_.phi);
    t.eta = static_cast<float>(onboard_out_.eta);
    send(t);
    ++stats_.telemetry;
  }
  return applied;
}

Command RobotLink::command(double now) {
  if (estop_) return Controller::safe_command();
  if (config_.onboard) return onboard_cmd_;
  if (have_cmd_ && now <= cmd_until_) return cmd_;
  if (!watchdog_) {
    watchdog_ = true;
    if (have_cmd_) {
      ++stats_.watchdog_trips;
      events_ |= static_cast<unsigned>(RobotEvent::watchdog);
    }
  }
  return Controller::safe_command();
}

void RobotLink::poll(double now) {
  if (session_ && now - last_rx_ > config_.session_timeout) {
    session_ = false;
    have_cmd_ = false;
    events_ |= static_cast<unsigned>(RobotEvent::session_closed);
  }
  if (!session_ && now - last_hello_ >= config_.hello_period) send_hello(now, false);
  if (now - last_heartbeat_ >= config_.heartbeat_period) {
    wire::Heartbeat h;
    h.time_us = to_us(now);
    if (have_host_hb_) {
      h.echo_us = host_hb_us_;
      h.echo_age_us = to_us(now - host_hb_at_);
    }
    h.state = static_cast<std::uint8_t>((estop_ ? wire::kStateEstop : 0) |
                                        (watchdog_ && !config_.onboard ? wire::kStateWatchdog : 0) |
                                        (config_.onboard ? wire::kStateOnboard : 0) |
                                        (session_ ? wire::kStateSession : 0));
    send(h);
    last_heartbeat_ = now;
  }
}

}  // namespace panservo::serial
