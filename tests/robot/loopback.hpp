// A robot and a host in one process, joined by two byte queues, with a clock the test moves:
// the host's side speaks the real codec (wire::Encoder, wire::Parser), the robot is
// panservo_robot with the simulated hardware. No allocation anywhere in it, so a test can
// count the robot's.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "panservo/robot/robot.hpp"
#include "panservo/robot/sim_hardware.hpp"
#include "panservo/serial/convert.hpp"
#include "panservo/serial/messages.hpp"
#include "panservo/serial/params_wire.hpp"

namespace panservo::test {

// A bounded byte queue.
class ByteQueue {
 public:
  bool push(const std::uint8_t* d, std::size_t n) {
    if (n > buf_.size() - size()) return false;
    for (std::size_t i = 0; i < n; ++i) buf_[(tail_++) % buf_.size()] = d[i];
    return true;
  }
  std::size_t pop(std::uint8_t* d, std::size_t n) {
    std::size_t k = 0;
    while (k < n && head_ != tail_) d[k++] = buf_[(head_++) % buf_.size()];
    return k;
  }
  std::size_t size() const { return tail_ - head_; }

 private:
  std::array<std::uint8_t, 1 << 14> buf_{};
  std::size_t head_ = 0, tail_ = 0;
};

class ManualClock final : public robot::Clock {
 public:
  double now() noexcept override { return t; }
  double t = 0;
};

class QueueTransport final : public robot::Transport {
 public:
  QueueTransport(ByteQueue& in, ByteQueue& out) : in_(in), out_(out) {}
  long read(std::uint8_t* buf, std::size_t n) noexcept override {
    return static_cast<long>(in_.pop(buf, n));
  }
  bool write(const std::uint8_t* d, std::size_t n) noexcept override { return out_.push(d, n); }

 private:
  ByteQueue &in_, &out_;
};

// The host's end: sends messages, reads the robot's frames.
class ScriptedHost {
 public:
  ScriptedHost(ByteQueue& to_robot, ByteQueue& from_robot) : to_(to_robot), from_(from_robot) {}

  template <class M>
  void send(const M& m) {
    std::uint8_t buf[wire::kMaxWire];
    to_.push(buf, enc_.encode(m, buf));
  }
  void send_raw(const std::uint8_t* d, std::size_t n) { to_.push(d, n); }
  void hello() {
    wire::Hello h;
    h.role = wire::Role::host;
    h.schema = serial::link_schema_hash();
    send(h);
  }
  // Calls f(frame) for every frame the robot sent since the last call.
  template <class F>
  void drain(F f) {
    std::uint8_t b;
    while (from_.pop(&b, 1))
      if (parser_.push(b)) f(parser_.frame());
  }
  const wire::ParserStats& stats() const { return parser_.stats(); }

 private:
  ByteQueue &to_, &from_;
  wire::Encoder enc_;
  wire::Parser parser_;
};

// Everything together: robot.step() / host.* / clock.t.
struct Loopback {
  explicit Loopback(const robot::RobotConfig& c,
                    const BodyState& start = {0.8, -3.5, 1.5708, 0.25, 0, 0})
      : transport(to_robot, from_robot),
        hw(clock, c.sensor, start),
        robot(c, transport, clock, hw),
        host(to_robot, from_robot) {}
  ByteQueue to_robot, from_robot;
  ManualClock clock;
  QueueTransport transport;
  robot::SimHardware hw;
  robot::Robot robot;
  ScriptedHost host;
};

inline constexpr double kPeriod = 0.005, kTick = 0.001;

// The host's part of a closed loop: answers every MEASUREMENT with its controller's COMMAND,
// counts the rest. Allocates nothing.
struct HostSide {
  explicit HostSide(const robot::RobotConfig& c) : ctl(c.sensor, c.nf, c.controller, c.upsilon2) {}
  Controller ctl;
  bool answer = true;
  int bad = 0, hellos = 0, acks = 0, acks_rejected = 0, telemetry = 0, measurements = 0;
  wire::Telemetry last_tel;

  void serve(Loopback& lb) {
    lb.host.drain([&](const wire::Frame& f) {
      switch (f.type) {
        case wire::MsgType::hello:
          ++hellos;
          break;
        case wire::MsgType::measurement: {
          wire::MeasurementMsg m;
          if (!wire::decode(f, m)) {
            ++bad;
            break;
          }
          ++measurements;
          if (!answer) break;
          const ControllerOutput o = ctl.evaluate(serial::from_wire(m, lb.clock.t));
          ctl.commit(o);
          lb.host.send(serial::to_wire(o.cmd, f.seq, 0.2));
          break;
        }
        case wire::MsgType::ack: {
          wire::Ack a;
          if (!wire::decode(f, a)) {
            ++bad;
            break;
          }
          ++acks;
          acks_rejected += a.result != wire::AckResult::accepted;
          break;
        }
        case wire::MsgType::telemetry:
          bad += !wire::decode(f, last_tel);
          ++telemetry;
          break;
        default:
          break;
      }
    });
  }
};

// A second controller fed what the robot's saw, in the same order with the same gains: counts
// the ticks whose commands are the robot's bit for bit (call after each step()).
struct Twin {
  explicit Twin(const robot::RobotConfig& c) : ctl(c.sensor, c.nf, c.controller, c.upsilon2) {}
  Controller ctl;
  int ticks = 0, same = 0;

  void check(const robot::Robot& r) {
    ctl.set_config(r.params());
    const ControllerOutput o = ctl.evaluate(r.last_measurement());
    ctl.commit(o);
    const Command& c = r.last_output().cmd;
    ++ticks;
    same += std::memcmp(&o.cmd.v1, &c.v1, sizeof(double)) == 0 &&
            std::memcmp(&o.cmd.v3, &c.v3, sizeof(double)) == 0 &&
            std::memcmp(&o.cmd.u2, &c.u2, sizeof(double)) == 0 && o.cmd.brake == c.brake;
  }
};

// Runs the loop for `seconds`: the host served and robot.service() every millisecond, a
// control tick every period.
inline void run(Loopback& lb, HostSide& host, double seconds) {
  const double end = lb.clock.t + seconds;
  while (lb.clock.t < end) {
    for (int k = 0; k < 5; ++k) {
      lb.clock.t += kTick;
      host.serve(lb);
      if (k < 4) lb.robot.service();
    }
    lb.robot.step();
  }
}

}  // namespace panservo::test
