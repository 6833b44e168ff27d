// HostLink, the host's protocol state machine, against a RobotLink in memory: frames passed by
// hand, time advanced by hand (no port, no thread, no clock).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "panservo/core/plant.hpp"
#include "panservo/serial/convert.hpp"
#include "panservo/serial/host_link.hpp"
#include "panservo/serial/params_wire.hpp"
#include "panservo/serial/robot_link.hpp"

using namespace panservo;
using namespace panservo::serial;

namespace {

const SensorModel kSensor{};  // h = 1 m, 45 degrees: docs/model.md's example
const BodyState kStart{0.8, -3.5, 1.5708, 0.25, 0, 0};

Measurement meas(double t) {
  return measure_state(kSensor, kStart, t);
}

struct HostWire final : FrameSink {
  bool open = true;
  std::vector<std::uint8_t> bytes;
  bool ready() const override { return open; }
  void write(const std::uint8_t* d, std::size_t n) override { bytes.insert(bytes.end(), d, d + n); }
};

struct RobotWire final : ByteSink {
  std::vector<std::uint8_t> bytes;
  void write(const std::uint8_t* d, std::size_t n) override { bytes.insert(bytes.end(), d, d + n); }
};

// A host and a robot joined by hand. Host time and robot time are the same clock unless a
// test passes them apart.
struct Bench {
  explicit Bench(const RobotLinkConfig& rc = {}, Controller* onboard = nullptr)
      : robot(rc, rw, onboard) {}

  // What the host wrote reaches the robot at robot time t.
  void to_robot(double t) {
    const std::vector<std::uint8_t> b = std::move(hw.bytes);
    hw.bytes.clear();
    for (std::uint8_t x : b)
      if (tap.push(x)) sent.push_back(tap.frame());
    robot.receive(b.data(), b.size(), t);
  }
  // What the robot wrote reaches the host at host time t, through a parser as in SerialBackend.
  void to_host(double t) {
    const std::vector<std::uint8_t> b = std::move(rw.bytes);
    rw.bytes.clear();
    for (std::uint8_t x : b) {
      if (!parser.push(x)) continue;
      host.receive(parser.frame(), t);
      if (host.take_sequence_reset()) parser.reset_sequence();
    }
  }
  // Both ways until neither has anything to say.
  void exchange(double t) {
    for (int i = 0; i < 8 && (!hw.bytes.empty() || !rw.bytes.empty()); ++i) {
      to_robot(t);
      to_host(t);
    }
  }
  // Handshake from an opened port, then one measurement: the link is up.
  void connect(double t) {
    host.opened(t);
    exchange(t);
    robot.control(meas(t), 0, kStart, t);
    exchange(t);
  }
  // The frames of type M the host has sent (and the robot received).
  template <class M>
  std::vector<M> sent_of() const {
    std::vector<M> out;
    for (const wire::Frame& f : sent) {
      M m = empty_message<M>();
      if (decode(f, m)) out.push_back(m);
    }
    return out;
  }
  int count(const std::vector<HostEvent>& ev, HostEventType type) const {
    int n = 0;
    for (const HostEvent& e : ev) n += e.type == type;
    return n;
  }

  HostWire hw;
  RobotWire rw;
  HostLink host{HostLinkConfig{}, kSensor, hw};
  RobotLink robot;
  wire::Parser parser, tap;
  std::vector<wire::Frame> sent;
};

}  // namespace

TEST(HostLink, HandshakeAndHelloRetries) {
  Bench b;
  b.host.opened(0);
  ASSERT_EQ(b.sent_of<wire::Hello>().size(), 0u);  // not passed yet
  b.to_robot(0);
  ASSERT_EQ(b.sent_of<wire::Hello>().size(), 1u);
  EXPECT_EQ(b.sent_of<wire::Hello>()[0].role, wire::Role::host);
  b.rw.bytes.clear();  // the robot's answer is lost
  // HELLO again every 500 ms until the robot's comes.
  b.host.poll(0.3);
  b.to_robot(0.3);
  EXPECT_EQ(b.sent_of<wire::Hello>().size(), 1u);
  b.host.poll(0.5);
  b.to_robot(0.5);
  EXPECT_EQ(b.sent_of<wire::Hello>().size(), 2u);
  EXPECT_FALSE(b.host.session());
  b.to_host(0.5);
  EXPECT_TRUE(b.host.session());
  EXPECT_FALSE(b.host.link_up());
  auto ev = b.host.take_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].type, HostEventType::session);
  EXPECT_EQ(ev[0].side, ControlSide::host);
  EXPECT_EQ(describe(ev[0]), "robot HELLO: protocol 1, host control");
  b.host.poll(1.5);
  b.to_robot(1.5);
  EXPECT_EQ(b.sent_of<wire::Hello>().size(), 2u);  // answered: no more

  // The first measurement brings the link up, and its COMMAND answers it.
  b.robot.control(meas(1.6), 0, kStart, 1.6);
  b.to_host(1.601);
  EXPECT_TRUE(b.host.link_up());
  ev = b.host.take_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].type, HostEventType::link_up);
  EXPECT_EQ(describe(ev[0]), "link up at t=1.601 s (host in control)");
  ASSERT_TRUE(b.host.fresh());
  const Measurement m = b.host.take();
  EXPECT_FALSE(b.host.fresh());
  EXPECT_TRUE(m.valid);
  EXPECT_DOUBLE_EQ(m.t, 1.601);  // host time of arrival
  EXPECT_NEAR(m.y[1], meas(1.6).y[1], 1e-6);
  EXPECT_NEAR(b.host.state().p1, kStart.p1, 1e-4);  // from c^-1(y)
  EXPECT_DOUBLE_EQ(b.host.measurement_arrival(), 1.601);
  EXPECT_TRUE(b.host.command(Command{0.5, 0.1, 0.2, false}));
  EXPECT_FALSE(b.host.command(Command{0.5, 0.1, 0.2, false}));  // one per measurement
  b.to_robot(1.602);
  const Command u = b.robot.command(1.603);
  EXPECT_FALSE(u.brake);
  EXPECT_FLOAT_EQ(static_cast<float>(u.v1), 0.5f);
  const auto cmds = b.sent_of<wire::CommandMsg>();
  ASSERT_EQ(cmds.size(), 1u);
  EXPECT_EQ(cmds[0].expiry_ms, 200);
  EXPECT_EQ(b.robot.stats().commands, 1u);
  EXPECT_EQ(b.host.counts().measurements, 1u);
  EXPECT_EQ(b.host.counts().commands, 1u);
  EXPECT_EQ(b.host.stats().unknown, 0u);
  EXPECT_EQ(b.host.stats().robot_period_us, 5000u);
  EXPECT_EQ(b.parser.stats().dropped_seq, 0u);
}

TEST(HostLink, RobotRestartAndStrangers) {
  Bench b;
  // A robot HELLO without the reply bit (it restarted): the host answers with its own.
  b.robot.poll(0);
  b.to_host(0);
  EXPECT_TRUE(b.host.session());
  b.to_robot(0);
  EXPECT_EQ(b.sent_of<wire::Hello>().size(), 1u);
  EXPECT_TRUE(b.robot.host_session());

  // A measurement before the handshake is not used; nor is one from another schema.
  Bench c;
  c.robot.control(meas(0), 0, kStart, 0);
  c.to_host(0.001);
  EXPECT_FALSE(c.host.fresh());
  EXPECT_FALSE(c.host.link_up());
  wire::Encoder enc;
  wire::Hello h;
  h.role = wire::Role::robot;
  h.schema = 0x12345678;
  std::uint8_t buf[wire::kMaxWire];
  const std::size_t n = enc.encode(h, buf);
  // A robot repeating it a thousand times is refused a thousand times, and said once.
  for (int rep = 0; rep < 1000; ++rep)
    for (std::size_t i = 0; i < n; ++i)
      if (c.parser.push(buf[i])) c.host.receive(c.parser.frame(), 0.01);
  EXPECT_FALSE(c.host.session());
  EXPECT_EQ(c.host.stats().hellos_refused, 1000u);
  const auto ev = c.host.take_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].type, HostEventType::refused);
  EXPECT_EQ(ev[0].schema, 0x12345678u);
  EXPECT_NE(describe(ev[0]).find("schema 0x12345678; this host speaks 1"), std::string::npos);
  // No measurement since the reset: an invalid one for the tick, no command due.
  c.host.reset(1.0, kStart);
  const Measurement none = c.host.invalid(1.25);
  EXPECT_FALSE(none.valid);
  EXPECT_DOUBLE_EQ(none.t, 0.25);
  EXPECT_DOUBLE_EQ(none.theta, kStart.theta);
  EXPECT_FALSE(c.host.command(Command{}));
  EXPECT_EQ(c.host.measurement_age(1.25), -1);
  EXPECT_EQ(c.host.heartbeat_age(1.25), -1);
}

TEST(HostLink, LinkLostAfterTheTimeoutAndRecovered) {
  Bench b;
  b.connect(1.0);
  ASSERT_TRUE(b.host.link_up());
  b.host.take_events();
  b.host.take();
  b.host.poll(1.09);
  EXPECT_TRUE(b.host.link_up());
  EXPECT_FALSE(b.host.take_sequence_reset());
  b.host.poll(1.11);  // 110 ms without a measurement
  EXPECT_FALSE(b.host.link_up());
  EXPECT_FALSE(b.host.session());
  EXPECT_TRUE(b.host.take_sequence_reset());
  EXPECT_EQ(b.host.stats().link_lost, 1);
  auto ev = b.host.take_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].type, HostEventType::link_lost);
  EXPECT_EQ(describe(ev[0]),
            "link lost at t=1.110 s: no measurement for 110 ms; ESTOP sent, reconnecting");
  // ESTOP engage first: the robot brakes.
  b.to_robot(1.111);
  ASSERT_FALSE(b.sent_of<wire::Estop>().empty());
  EXPECT_EQ(b.sent_of<wire::Estop>().back().action, wire::EstopAction::engage);
  EXPECT_EQ(b.sent_of<wire::Estop>().back().reason, wire::EstopReason::link_lost);
  EXPECT_TRUE(b.robot.estopped());
  b.to_host(1.112);  // its ACK of the ESTOP: nothing to match
  EXPECT_EQ(b.host.stats().unknown, 0u);
  // No commands while lost; measurements are not used before a new handshake.
  EXPECT_FALSE(b.host.command(Command{0.5, 0, 0, false}));
  b.robot.control(meas(1.2), 0, kStart, 1.2);
  b.to_host(1.2);
  EXPECT_FALSE(b.host.fresh());
  EXPECT_FALSE(b.host.link_up());
  // HELLO again 500 ms after the last one; the next measurement brings the link back and the
  // link-loss e-stop is released.
  b.host.poll(1.4);
  b.to_robot(1.4);
  EXPECT_EQ(b.sent_of<wire::Hello>().size(), 1u);
  b.host.poll(1.5);
  b.exchange(1.5);
  EXPECT_EQ(b.sent_of<wire::Hello>().size(), 2u);
  EXPECT_TRUE(b.host.session());
  b.robot.control(meas(1.51), 0, kStart, 1.51);
  b.exchange(1.51);
  EXPECT_TRUE(b.host.link_up());
  EXPECT_EQ(b.sent_of<wire::Estop>().back().action, wire::EstopAction::release);
  EXPECT_FALSE(b.robot.estopped());
  ev = b.host.take_events();
  EXPECT_EQ(b.count(ev, HostEventType::session), 1);
  EXPECT_EQ(b.count(ev, HostEventType::link_up), 1);
  EXPECT_TRUE(b.host.fresh());

  // A failed port: lost at once; nothing is written (nor numbered) while it cannot be.
  const std::size_t before = b.sent.size();
  b.hw.open = false;
  b.host.lose(1.52, "the port failed");
  EXPECT_FALSE(b.host.link_up());
  EXPECT_EQ(b.host.stats().link_lost, 2);
  b.host.lose(1.53, "again");  // already lost: nothing
  EXPECT_EQ(b.host.stats().link_lost, 2);
  b.hw.open = true;
  b.host.opened(1.6);
  b.exchange(1.6);
  EXPECT_EQ(b.sent.size(), before + 1);  // the HELLO
  EXPECT_EQ(b.robot.stats().parser.dropped_seq, 0u);
}

TEST(HostLink, EstopRoundTrip) {
  Bench b;
  b.connect(1.0);
  b.host.take_events();
  b.host.take();
  // Wanted: commands are the safe one at once; the ESTOP goes out with the next poll.
  b.host.set_estop(true);
  EXPECT_TRUE(b.host.command(Command{0.5, 0.1, 0.2, false}));
  b.host.poll(1.001);
  EXPECT_TRUE(b.host.estop_sent());
  b.to_robot(1.002);
  EXPECT_TRUE(b.sent_of<wire::CommandMsg>().back().flags & wire::kCmdBrake);
  EXPECT_TRUE(b.robot.estopped());
  EXPECT_EQ(b.robot.last_estop_reason(), wire::EstopReason::operator_request);
  auto ev = b.host.take_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].type, HostEventType::estop);
  EXPECT_TRUE(ev[0].on);
  EXPECT_EQ(describe(ev[0]), "operator e-stop engaged");
  // The host's heartbeat says it holds the e-stop; the robot's says it is latched.
  EXPECT_TRUE(b.sent_of<wire::Heartbeat>().back().state & wire::kStateEstop);
  b.robot.poll(1.05);
  b.to_host(1.05);
  EXPECT_TRUE(b.host.stats().robot_estopped);
  // Sent once, not at every poll.
  const std::size_t estops = b.sent_of<wire::Estop>().size();
  b.host.poll(1.06);
  b.to_robot(1.06);
  EXPECT_EQ(b.sent_of<wire::Estop>().size(), estops);

  b.host.set_estop(false);
  b.host.poll(1.07);
  b.to_robot(1.07);
  EXPECT_EQ(b.sent_of<wire::Estop>().back().action, wire::EstopAction::release);
  EXPECT_FALSE(b.robot.estopped());
  ev = b.host.take_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(describe(ev[0]), "operator e-stop released");
  b.robot.poll(1.16);
  b.to_host(1.16);
  EXPECT_FALSE(b.host.stats().robot_estopped);
  EXPECT_EQ(b.host.stats().unknown, 0u);  // the ESTOP ACKs are not unknown frames
}

TEST(HostLink, ParamsAcceptedAndRejected) {
  Bench b;
  b.connect(1.0);
  b.host.take_events();
  ControllerConfig cc;
  cc.gains.k1 = 5.0;
  const wire::Params good = to_wire(cc);
  cc.gains.k1 = -1;
  const wire::Params bad = to_wire(cc);
  ASSERT_TRUE(params_valid(good));
  ASSERT_FALSE(params_valid(bad));
  b.host.queue_params(good);
  b.host.queue_params(bad);
  EXPECT_EQ(b.host.params_unanswered(), 0u);  // queued, not sent
  b.host.poll(1.01);
  EXPECT_EQ(b.host.params_unanswered(), 2u);
  EXPECT_EQ(b.host.stats().params_sent, 2);
  b.to_robot(1.01);
  ASSERT_EQ(b.sent_of<wire::Params>().size(), 2u);
  EXPECT_EQ(b.robot.params().gains.k1, 5.0);
  EXPECT_EQ(b.robot.stats().params_rejected, 1u);
  std::vector<std::uint16_t> seqs;
  for (const wire::Frame& f : b.sent)
    if (f.type == wire::MsgType::params) seqs.push_back(f.seq);
  b.to_host(1.02);
  EXPECT_EQ(b.host.params_unanswered(), 0u);
  EXPECT_EQ(b.host.stats().params_acked, 1);
  EXPECT_EQ(b.host.stats().params_rejected, 1);
  auto ev = b.host.take_events();
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].type, HostEventType::params);
  EXPECT_EQ(ev[0].seq, seqs[0]);
  EXPECT_TRUE(ev[0].on);
  EXPECT_EQ(ev[1].seq, seqs[1]);
  EXPECT_FALSE(ev[1].on);
  char want[96];
  std::snprintf(want, sizeof want, "PARAMS seq %u accepted by the robot at t=0.000 s", seqs[0]);
  ev[0].t = 0;
  EXPECT_EQ(describe(ev[0]), want);

  // An ACK of a PARAMS never sent (or answered twice) matches nothing.
  wire::Encoder enc;
  wire::Ack a;
  a.acked_seq = seqs[0];
  a.acked_type = wire::MsgType::params;
  std::uint8_t buf[wire::kMaxWire];
  wire::Parser p;
  const std::size_t n = enc.encode(a, buf);
  for (std::size_t i = 0; i < n; ++i)
    if (p.push(buf[i])) b.host.receive(p.frame(), 1.03);
  EXPECT_EQ(b.host.stats().params_acked, 1);
  EXPECT_FALSE(b.host.has_events());
}

TEST(HostLink, HeartbeatRoundTripFromGivenTimes) {
  Bench b;
  // The robot's clock is 8 s ahead of the host's: only differences on each side count.
  b.host.poll(2.0);  // HELLO and HEARTBEAT time 2.000000
  ASSERT_EQ(b.hw.bytes.empty(), false);
  b.to_robot(10.0);
  b.robot.poll(10.004);  // echoes it, held 4 ms
  b.to_host(2.010);
  // rtt = 10 ms on the host's clock - 4 ms at the robot.
  EXPECT_DOUBLE_EQ(b.host.stats().rtt_ms, 6.0);
  EXPECT_DOUBLE_EQ(b.host.heartbeat_age(2.05), 2.05 - 2.010);
  // The host echoes the robot's heartbeat: its time and how long the host held it.
  b.host.poll(2.110);
  b.to_robot(10.12);
  const wire::Heartbeat h = b.sent_of<wire::Heartbeat>().back();
  EXPECT_EQ(h.time_us, 2'110'000u);
  EXPECT_EQ(h.echo_us, 10'004'000u);
  EXPECT_EQ(h.echo_age_us, 100'000u);
  EXPECT_TRUE(h.state & wire::kStateSession);
  EXPECT_EQ(b.host.next_heartbeat(), 2.110 + 0.1);
  // An echo that makes no sense (10 s or more) leaves the last round trip.
  wire::Encoder enc;
  wire::Heartbeat odd;
  odd.time_us = 1;
  odd.echo_us = 1'000'000;
  std::uint8_t buf[wire::kMaxWire];
  wire::Parser p;
  const std::size_t n = enc.encode(odd, buf);
  for (std::size_t i = 0; i < n; ++i)
    if (p.push(buf[i])) b.host.receive(p.frame(), 20.0);
  EXPECT_DOUBLE_EQ(b.host.stats().rtt_ms, 6.0);
}

TEST(HostLink, SupersededMeasurements) {
  Bench b;
  b.connect(1.0);
  b.host.take();
  // Two measurements before the host takes one: the first is superseded, the newest answered.
  b.robot.control(meas(1.005), 0, kStart, 1.005);
  b.to_host(1.005);
  const std::uint16_t second = [&] {
    b.robot.control(meas(1.010), 0, kStart, 1.010);
    std::uint16_t s = 0;
    wire::Parser p;
    for (std::uint8_t x : b.rw.bytes)
      if (p.push(x) && p.frame().type == wire::MsgType::measurement) s = p.frame().seq;
    return s;
  }();
  b.to_host(1.0101);
  EXPECT_EQ(b.host.stats().meas_superseded, 1u);
  EXPECT_EQ(b.host.counts().measurements, 3u);
  const Measurement m = b.host.take();
  EXPECT_DOUBLE_EQ(m.t, 1.0101);
  ASSERT_TRUE(b.host.command(Command{0.1, 0, 0, false}));
  b.to_robot(1.011);
  EXPECT_EQ(b.sent_of<wire::CommandMsg>().back().meas_seq, second);
  EXPECT_EQ(b.robot.stats().commands, 1u);
  // A non-finite command goes out as the safe one.
  b.robot.control(meas(1.015), 0, kStart, 1.015);
  b.to_host(1.015);
  b.host.take();
  ASSERT_TRUE(b.host.command(Command{std::nan(""), 0, 0, false}));
  b.to_robot(1.016);
  EXPECT_TRUE(b.sent_of<wire::CommandMsg>().back().flags & wire::kCmdBrake);
  // reset() starts the counters of a run again, not the running totals.
  b.host.reset(2.0, kStart);
  EXPECT_EQ(b.host.stats().meas_superseded, 0u);
  EXPECT_EQ(b.host.counts().measurements, 4u);
}

// A robot running the controller on board, sending TELEMETRY every tick, its link up.
struct OnboardBench {
  static RobotLinkConfig config() {
    RobotLinkConfig rc;
    rc.onboard = true;
    rc.telemetry_every = 1;
    return rc;
  }
  OnboardBench() {
    b.host.opened(0);
    b.exchange(0);
  }
  Controller ctl{kSensor, NfParams{}, ControllerConfig{}, 1.0};
  Bench b{config(), &ctl};
};

TEST(HostLink, OnboardRobotIsMonitored) {
  OnboardBench ob;
  Bench& b = ob.b;
  EXPECT_EQ(b.host.side(), ControlSide::robot);
  auto ev = b.host.take_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(describe(ev[0]),
            "robot HELLO: protocol 1, onboard mode (the robot's controller drives)");
  const Command applied = b.robot.control(meas(0.005), 0, kStart, 0.005);
  b.to_host(0.006);
  EXPECT_TRUE(b.host.link_up());
  ASSERT_TRUE(b.host.fresh());
  EXPECT_TRUE(b.host.take().valid);
  EXPECT_FALSE(b.host.command(Command{0.5, 0, 0, false}));  // the robot drives
  b.host.brake();
  EXPECT_TRUE(b.hw.bytes.empty());
  EXPECT_FLOAT_EQ(static_cast<float>(b.host.stats().robot_cmd.v1), static_cast<float>(applied.v1));
  EXPECT_NEAR(b.host.state().p1, kStart.p1, 1e-6);  // the robot's own estimate
  EXPECT_EQ(b.host.stats().robot_period_us, 5000u);
}

// A MEASUREMENT with valid flags and an absurd value (3.4e38 fits in float32) is
// refused as invalid: the controller gets no y, ydot or theta of it, the host's state keeps the
// last plausible one, and no huge command goes out (docs/link.md, "Plausibility").
TEST(HostLink, ImplausibleMeasurementsAreRefusedAsInvalid) {
  Bench b;
  b.connect(1.0);
  ASSERT_TRUE(b.host.take().valid);
  const BodyState before = b.host.state();
  const float huge = 3.4e38f;
  struct Case {
    const char* what;
    Measurement m;
    double thetadot;
  };
  std::vector<Case> cases;
  for (int i = 0; i < 3; ++i) {
    Measurement m = meas(1.0);
    m.ydot[i] = (i % 2 ? -1.0 : 1.0) * huge;
    cases.push_back({"ydot", m, 0});
  }
  for (double theta : {double(huge), -double(huge), 2e6}) {
    Measurement m = meas(1.0);
    m.theta = theta;
    cases.push_back({"theta", m, 0});
  }
  {
    Measurement m = meas(1.0);
    m.y[1] = 1e30;
    cases.push_back({"y", m, 0});
    cases.push_back({"thetadot", meas(1.0), -double(huge)});
  }
  double t = 1.0;
  std::uint64_t refused = 0;
  for (Case& c : cases) {
    t += 0.005;
    c.m.t = t;
    ASSERT_TRUE(c.m.valid) << c.what;
    b.robot.control(c.m, c.thetadot, kStart, t);
    b.to_host(t);
    ASSERT_TRUE(b.host.fresh()) << c.what;
    EXPECT_TRUE(b.host.link_up()) << c.what;  // an answer came: the link is not lost
    const Measurement got = b.host.take();
    EXPECT_FALSE(got.valid) << c.what;
    EXPECT_TRUE(got.y.isZero() && got.ydot.isZero()) << c.what;
    EXPECT_DOUBLE_EQ(got.theta, before.theta) << c.what;
    EXPECT_EQ(b.host.stats().meas_implausible, ++refused) << c.what;
    const BodyState s = b.host.state();
    EXPECT_EQ(s.p1, before.p1) << c.what;
    EXPECT_EQ(s.u1, before.u1) << c.what;
    EXPECT_EQ(s.theta, before.theta) << c.what;
    // What a controller might make of it: beyond the limit, out goes the safe command.
    ASSERT_TRUE(b.host.command(Command{2e40, 0, 0, false})) << c.what;
    b.to_robot(t + 0.001);
    EXPECT_TRUE(b.sent_of<wire::CommandMsg>().back().flags & wire::kCmdBrake) << c.what;
  }
  // A plausible one after them is used again.
  t += 0.005;
  b.robot.control(meas(t), 0, kStart, t);
  b.to_host(t);
  EXPECT_TRUE(b.host.take().valid);
  EXPECT_EQ(b.host.stats().meas_implausible, refused);
  // A NaN never crosses the wire: the codec drops the flag that vouched for it, so the
  // measurement is invalid, and its heading not passed on.
  Measurement nan_heading = meas(t + 0.002);
  nan_heading.theta = std::nan("");
  b.robot.control(nan_heading, 0, kStart, t + 0.002);
  b.to_host(t + 0.002);
  const Measurement no_heading = b.host.take();
  EXPECT_FALSE(no_heading.valid);
  EXPECT_TRUE(std::isfinite(no_heading.theta));
  // Values the flags do not vouch for are not looked at: a lost landmark may carry anything.
  Measurement lost = meas(t + 0.005);
  lost.valid = false;
  lost.y[0] = huge;
  b.robot.control(lost, 0, kStart, t + 0.005);
  b.to_host(t + 0.005);
  const Measurement got = b.host.take();
  EXPECT_FALSE(got.valid);
  EXPECT_TRUE(got.y.isZero());  // nor passed on
  EXPECT_EQ(b.host.stats().meas_implausible, refused);
}

// The limits themselves, one value at a time, for both frames that carry measurements.
TEST(HostLink, PlausibilityLimits) {
  wire::MeasurementMsg m;
  m.flags = wire::kMeasLandmark | wire::kMeasHeading;
  EXPECT_TRUE(plausible(m));
  m.y[2] = static_cast<float>(limits::kY);
  EXPECT_TRUE(plausible(m));
  m.y[2] = static_cast<float>(limits::kY * 1.01);
  EXPECT_FALSE(plausible(m));
  m.flags = wire::kMeasHeading;  // the landmark not seen: y is not looked at
  EXPECT_TRUE(plausible(m));
  m.theta = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(plausible(m));
  m = {};
  m.flags = wire::kMeasLandmark | wire::kMeasHeading;
  m.thetadot = static_cast<float>(limits::kThetadot * 2);
  EXPECT_FALSE(plausible(m));
  m.thetadot = 0;
  m.ydot[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(plausible(m));

  wire::Telemetry t;
  t.flags = wire::kMeasLandmark | wire::kMeasHeading | wire::kTelPhi;
  EXPECT_TRUE(plausible(t));
  for (float wire::Telemetry::*f :
       {&wire::Telemetry::p1, &wire::Telemetry::p2, &wire::Telemetry::alpha, &wire::Telemetry::u1,
        &wire::Telemetry::alphadot, &wire::Telemetry::v1, &wire::Telemetry::v3,
        &wire::Telemetry::u2, &wire::Telemetry::phi, &wire::Telemetry::eta, &wire::Telemetry::theta,
        &wire::Telemetry::thetadot}) {
    wire::Telemetry bad = t;
    bad.*f = -3.4e38f;
    EXPECT_FALSE(plausible(bad));
    bad.*f = std::numeric_limits<float>::quiet_NaN();
    EXPECT_FALSE(plausible(bad));
  }
}

// TELEMETRY of an onboard robot with an absurd estimate: refused too, so the trace keeps the
// last plausible state and robot command.
TEST(HostLink, ImplausibleTelemetryIsRefused) {
  OnboardBench ob;
  Bench& b = ob.b;
  b.robot.control(meas(0.005), 0, kStart, 0.005);
  b.to_host(0.006);
  ASSERT_TRUE(b.host.take().valid);
  const BodyState before = b.host.state();
  const double v1 = b.host.stats().robot_cmd.v1;
  BodyState absurd = kStart;
  absurd.u1 = 3.4e38;
  b.robot.control(meas(0.010), 0, absurd, 0.010);
  b.to_host(0.011);
  EXPECT_FALSE(b.host.take().valid);
  EXPECT_EQ(b.host.stats().meas_implausible, 1u);
  EXPECT_EQ(b.host.state().u1, before.u1);
  EXPECT_EQ(b.host.stats().robot_cmd.v1, v1);
}

namespace {

// Host and robot joined by a line that delays every byte by `delay` each way (the handshake
// too), run for `seconds` at the robot's 200 Hz; the host answers every measurement at once.
// Returns the host's events.
std::vector<HostEvent> run_delayed(Bench& b, double delay, double seconds) {
  struct Chunk {
    double at;
    std::vector<std::uint8_t> bytes;
  };
  std::vector<Chunk> up, down;  // robot -> host, host -> robot
  std::vector<HostEvent> events;
  b.host.opened(0);
  for (double t = 0.005; t < seconds; t += 0.005) {
    b.robot.control(meas(t), 0, kStart, t);
    b.robot.poll(t);
    if (!b.rw.bytes.empty()) up.push_back({t + delay, std::move(b.rw.bytes)});
    b.rw.bytes.clear();
    while (!up.empty() && up.front().at <= t) {
      b.rw.bytes = std::move(up.front().bytes);
      up.erase(up.begin());
      b.to_host(t);
    }
    if (b.host.fresh()) {
      b.host.take();
      b.host.command(Command{0.1, 0, 0, false});
    }
    b.host.poll(t);
    if (!b.hw.bytes.empty()) down.push_back({t + delay, std::move(b.hw.bytes)});
    b.hw.bytes.clear();
    while (!down.empty() && down.front().at <= t) {
      b.hw.bytes = std::move(down.front().bytes);
      down.erase(down.begin());
      b.to_robot(t);
    }
    for (HostEvent& e : b.host.take_events()) events.push_back(std::move(e));
  }
  return events;
}

}  // namespace

// With 120 ms of delay each way every command reaches the robot 240 ms after its measurement,
// beyond the robot's 200 ms watchdog: the robot applies none and brakes, the link stays up, and
// the host, hearing "braking" in the robot's heartbeats while it sends commands, declares one
// link fault (docs/link.md, "Link faults"). With 20 ms each way there is none.
TEST(HostLink, CommandsArrivingStaleAreALinkFault) {
  {
    Bench b;
    const std::vector<HostEvent> ev = run_delayed(b, 0.12, 3.0);
    EXPECT_TRUE(b.host.link_up());
    EXPECT_EQ(b.host.stats().link_lost, 0);
    EXPECT_EQ(b.robot.stats().commands, 0u);
    EXPECT_GT(b.robot.stats().stale_commands, 100u);
    EXPECT_EQ(b.host.stats().link_faults, 1);
    EXPECT_TRUE(b.host.stats().commands_unapplied);
    ASSERT_EQ(b.count(ev, HostEventType::fault), 1);
    for (const HostEvent& e : ev)
      if (e.type == HostEventType::fault) {
        EXPECT_TRUE(e.on);
        EXPECT_LT(e.t, 1.5);  // within a few heartbeats of the first commands
        EXPECT_NE(describe(e).find("LINK FAULT at t="), std::string::npos) << describe(e);
        EXPECT_NE(describe(e).find("applies none of the commands sent"), std::string::npos);
      }
  }
  {
    Bench b;
    const std::vector<HostEvent> ev = run_delayed(b, 0.02, 3.0);
    EXPECT_GT(b.robot.stats().commands, 300u);
    EXPECT_EQ(b.host.stats().link_faults, 0);
    EXPECT_FALSE(b.host.stats().commands_unapplied);
    EXPECT_EQ(b.count(ev, HostEventType::fault), 0);
  }
}
