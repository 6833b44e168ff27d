// The link in one process: the termios transport on pseudo-terminals, the robot-side library's
// safety rules, the "serial" back-end against a robot thread over a pty, and the replay
// back-end.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

#include "panservo/app/session.hpp"
#include "panservo/core/params.hpp"
#include "panservo/core/plant.hpp"
#include "panservo/replay/replay_backend.hpp"
#include "panservo/scene/trace.hpp"
#include "panservo/serial/convert.hpp"
#include "panservo/serial/params_wire.hpp"
#include "panservo/serial/posix_serial.hpp"
#include "panservo/serial/robot_link.hpp"
#include "panservo/serial/serial_backend.hpp"
#include "pty_cable.hpp"

using namespace panservo;
using namespace panservo::serial;
using panservo::test::open_pty;
using panservo::test::Pty;

namespace {

Scene default_scene() {
  return load_scene_file(PANSERVO_SOURCE_DIR "/tests/scenes/model_example.toml");
}

// Collects what a RobotLink writes and parses it as the host would.
struct Capture final : ByteSink {
  wire::Parser parser;
  std::vector<wire::Frame> frames;
  void write(const std::uint8_t* d, std::size_t n) override {
    for (std::size_t i = 0; i < n; ++i)
      if (parser.push(d[i])) frames.push_back(parser.frame());
  }
  template <class M>
  std::vector<M> all() const {
    std::vector<M> out;
    for (const auto& f : frames) {
      M m = empty_message<M>();
      if (decode(f, m)) out.push_back(m);
    }
    return out;
  }
};

// Plays the host against a RobotLink without any I/O.
struct FakeHost {
  wire::Encoder enc;
  template <class M>
  void send(RobotLink& r, const M& m, double now) {
    std::uint8_t b[wire::kMaxWire];
    const std::size_t n = enc.encode(m, b);
    r.receive(b, n, now);
  }
  void hello(RobotLink& r, double now) {
    wire::Hello h;
    h.role = wire::Role::host;
    h.schema = link_schema_hash();
    send(r, h, now);
  }
};

Measurement start_measurement(const Scene& s, double t) {
  return measure_state(s.sensor, s.initial, t);
}

}  // namespace

TEST(Transport, PtyBothWaysRawAndErrors) {
  Pty p = open_pty();
  PosixSerial slave(p.path, 115200);
  ASSERT_TRUE(slave.open()) << slave.error();
  PosixSerial master(p.master, "master", 115200);
  p.master = -1;  // owned by `master` now
  // Every byte value, zeros and control characters included, passes unchanged (raw mode).
  std::vector<std::uint8_t> all(256);
  for (int i = 0; i < 256; ++i) all[i] = static_cast<std::uint8_t>(i);
  ASSERT_EQ(master.write(all.data(), all.size()), 256);
  std::vector<std::uint8_t> got;
  std::uint8_t buf[512];
  for (int tries = 0; tries < 50 && got.size() < 256; ++tries) {
    const long n = slave.read(buf, sizeof buf, 20);
    ASSERT_GE(n, 0);
    got.insert(got.end(), buf, buf + n);
  }
  EXPECT_EQ(got, all);
  ASSERT_EQ(slave.write(all.data(), 10), 10);
  EXPECT_GT(master.read(buf, sizeof buf, 100), 0);
  EXPECT_EQ(slave.read(buf, sizeof buf, 10), 0);  // nothing more: a timeout, not an error
  ::close(p.slave);

  PosixSerial missing("/nonexistent/ttyUSB9", 115200);
  EXPECT_FALSE(missing.open());
  EXPECT_NE(missing.error().find("/nonexistent/ttyUSB9"), std::string::npos);
  PosixSerial odd(p.path, 12345);
  EXPECT_FALSE(odd.open());
  EXPECT_NE(odd.error().find("baud"), std::string::npos);
  EXPECT_THROW(parse_serial_spec("/dev/ttyUSB0@12x"), std::invalid_argument);
  EXPECT_THROW(parse_serial_spec(""), std::invalid_argument);
  EXPECT_EQ(parse_serial_spec("/dev/ttyACM0@921600").baud, 921600);
  EXPECT_EQ(parse_serial_spec("/dev/ttyACM0").baud, 115200);
}

TEST(Transport, HangupIsReported) {
  Pty p = open_pty();
  PosixSerial slave(p.path, 115200);
  ASSERT_TRUE(slave.open());
  ::close(p.slave);
  ::close(p.master);  // the other end goes away
  std::uint8_t b[16];
  long n = 0;
  for (int i = 0; i < 5 && n == 0; ++i) n = slave.read(b, sizeof b, 20);
  EXPECT_EQ(n, -1);
  EXPECT_FALSE(slave.is_open());
}

TEST(RobotLink, HandshakeCommandsAndWatchdog) {
  const Scene s = default_scene();
  Capture out;
  RobotLinkConfig cfg;  // watchdog 200 ms
  RobotLink robot(cfg, out, nullptr);
  FakeHost host;
  robot.poll(0);
  ASSERT_FALSE(out.all<wire::Hello>().empty());  // announces itself
  EXPECT_FALSE(out.all<wire::Hello>()[0].flags & wire::kHelloReply);

  // A command before the handshake is refused.
  robot.control(start_measurement(s, 0), 0, s.initial, 0);
  wire::CommandMsg c = to_wire(Command{0.5, 0.1, 0.2, false}, out.frames.back().seq, 0.15);
  host.send(robot, c, 0.001);
  EXPECT_TRUE(robot.command(0.002).brake);
  EXPECT_EQ(robot.stats().stale_commands, 1u);

  host.hello(robot, 0.01);
  EXPECT_TRUE(robot.host_session());
  EXPECT_TRUE(out.all<wire::Hello>().back().flags & wire::kHelloReply);

  robot.control(start_measurement(s, 0.02), 0, s.initial, 0.02);
  c.meas_seq = out.frames.back().seq;
  host.send(robot, c, 0.021);
  Command u = robot.command(0.022);
  EXPECT_FALSE(u.brake);
  EXPECT_FLOAT_EQ(static_cast<float>(u.v1), 0.5f);
  EXPECT_NEAR(robot.stats().command_latency, 0.001, 1e-9);
  // Expiry 150 ms: still applied at 0.16, the safe command at 0.18 (before the watchdog).
  EXPECT_FALSE(robot.command(0.16).brake);
  EXPECT_TRUE(robot.command(0.18).brake);
  EXPECT_TRUE(robot.braking_for_watchdog());
  EXPECT_EQ(robot.stats().watchdog_trips, 1u);

  // With no expiry the watchdog decides: 200 ms.
  robot.control(start_measurement(s, 0.3), 0, s.initial, 0.3);
  c.meas_seq = out.frames.back().seq;
  c.expiry_ms = 0;
  host.send(robot, c, 0.3);
  EXPECT_FALSE(robot.command(0.49).brake);
  EXPECT_TRUE(robot.command(0.51).brake);
  EXPECT_TRUE(robot.take_events() & static_cast<unsigned>(RobotEvent::watchdog));

  // A command answering a measurement it never sent (stale, or another session's) is refused.
  c.meas_seq = static_cast<std::uint16_t>(c.meas_seq + 1000);
  host.send(robot, c, 0.52);
  EXPECT_TRUE(robot.command(0.53).brake);
}

TEST(RobotLink, EstopLatchesAndParamsAreAcknowledged) {
  const Scene s = default_scene();
  Controller ctl = make_controller(s);
  Capture out;
  RobotLinkConfig cfg;
  cfg.onboard = true;
  cfg.telemetry_every = 2;
  RobotLink robot(cfg, out, &ctl);
  FakeHost host;
  host.hello(robot, 0);
  // Onboard: the robot's controller drives; TELEMETRY every second tick.
  for (int i = 0; i < 4; ++i)
    robot.control(start_measurement(s, i * 0.005), 0, s.initial, i * 0.005);
  EXPECT_EQ(out.all<wire::Telemetry>().size(), 2u);
  Controller ref = make_controller(s);
  const ControllerOutput want = ref.evaluate(start_measurement(s, 0.015));
  EXPECT_NEAR(robot.command(0.016).v1, want.cmd.v1, 1e-12);

  // PARAMS k1 = 5: acknowledged and used by the next tick.
  ControllerConfig cc = ctl.config();
  cc.gains.k1 = 5.0;
  host.send(robot, to_wire(cc), 0.02);
  auto acks = out.all<wire::Ack>();
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].acked_type, wire::MsgType::params);
  EXPECT_EQ(acks[0].acked_seq, host.enc.next_seq() - 1);
  EXPECT_EQ(acks[0].result, wire::AckResult::accepted);
  EXPECT_EQ(robot.params().gains.k1, 5.0);
  const Measurement m = start_measurement(s, 0.025);
  const Command applied = robot.control(m, 0, s.initial, 0.025);
  Controller ref5 = make_controller(s);
  ref5.set_config(cc);
  EXPECT_NEAR(applied.v1, ref5.evaluate(m).cmd.v1, 1e-6);
  EXPECT_GT(std::abs(applied.v1 - ref.evaluate(m).cmd.v1), 1e-3);  // k1 made a difference

  // Bad gains are rejected and change nothing.
  cc.gains.k1 = -1;
  wire::Params bad = to_wire(cc);
  host.send(robot, bad, 0.03);
  EXPECT_EQ(out.all<wire::Ack>().back().result, wire::AckResult::rejected);
  EXPECT_EQ(robot.params().gains.k1, 5.0);

  // ESTOP latches the safe command, even over the onboard controller, until released.
  host.send(robot, wire::Estop{wire::EstopAction::engage, wire::EstopReason::operator_request},
            0.04);
  EXPECT_TRUE(robot.estopped());
  EXPECT_TRUE(robot.control(m, 0, s.initial, 0.045).brake);
  EXPECT_TRUE(robot.control(m, 0, s.initial, 0.05).brake);  // a tick that sends TELEMETRY
  EXPECT_TRUE(out.all<wire::Telemetry>().back().flags & wire::kTelEstop);
  EXPECT_TRUE(out.all<wire::Telemetry>().back().flags & wire::kTelBrake);
  host.send(robot, wire::Estop{wire::EstopAction::release, wire::EstopReason::operator_request},
            0.05);
  EXPECT_FALSE(robot.estopped());
  EXPECT_FALSE(robot.command(0.051).brake);
}

// An emulated robot on the master side of a pty, the "serial" back-end on the slave side.
class RobotThread {
 public:
  RobotThread(const Scene& s, int master_fd)
      : scene_(s),
        port_(master_fd, "robot", 115200),
        sink_(*this),
        link_(RobotLinkConfig{}, sink_, nullptr),
        plant_(s.sensor, s.initial),
        th_([this] { run(); }) {}
  ~RobotThread() {
    stop_ = true;
    th_.join();
  }
  std::atomic<bool> silent{false};  // stop sending (and reading), like a hung robot
  std::mutex mu;
  std::vector<Command> received;  // every command applied after a COMMAND arrived
  bool estopped() {
    std::lock_guard<std::mutex> lk(mu);
    return link_.estopped();
  }
  ControllerConfig params() {
    std::lock_guard<std::mutex> lk(mu);
    return link_.params();
  }
  BodyState state() {
    std::lock_guard<std::mutex> lk(mu);
    return plant_.state();
  }

 private:
  struct Sink final : ByteSink {
    explicit Sink(RobotThread& r) : r_(r) {}
    void write(const std::uint8_t* d, std::size_t n) override { r_.port_.write(d, n); }
    RobotThread& r_;
  };
  double now() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  void run() {
    std::uint8_t buf[512];
    double next = 0;
    while (!stop_) {
      const long n = port_.read(buf, sizeof buf, 1);
      if (silent) continue;
      std::lock_guard<std::mutex> lk(mu);
      const double t = now();
      if (n > 0) {
        const auto before = link_.stats().commands;
        link_.receive(buf, static_cast<std::size_t>(n), t);
        if (link_.stats().commands != before) received.push_back(link_.command(t));
      }
      if (t >= next) {
        plant_.advance(0.005, link_.command(t), nullptr);
        Measurement m = plant_.measure();
        m.t = t;
        link_.control(m, 0, plant_.state(), t);
        next += 0.005;
      }
      link_.poll(t);
    }
  }
  Scene scene_;
  PosixSerial port_;
  Sink sink_;
  RobotLink link_;
  IdealPlant plant_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  std::atomic<bool> stop_{false};
  std::thread th_;
};

// The "serial" back-end on the slave side of a pty driving a RobotThread on its master side,
// with the default scene's controller in a Runner.
struct HostOverPty {
  Scene s = default_scene();
  Pty p = open_pty();
  RobotThread robot{s, p.master};
  SerialLinkConfig cfg = [this] {
    SerialLinkConfig c;
    c.path = p.path;
    return c;
  }();
  SerialBackend host{cfg, s.sensor};
  Controller ctl = make_controller(s);
  Runner r{host, ctl, cfg.period, 1};
  HostOverPty() { r.reset(s.initial); }
  ~HostOverPty() { ::close(p.slave); }
};

TEST(SerialBackend, DrivesARobotOverAPty) {
  HostOverPty h;
  RobotThread& robot = h.robot;
  SerialBackend& host = h.host;
  Controller& ctl = h.ctl;
  Runner& r = h.r;
  ASSERT_TRUE(host.stats().port_open) << host.stats().error;
  double phi0 = -1;
  while (r.time() < 3.0) {
    r.step();
    if (phi0 < 0 && r.last().out.status == Status::ok) phi0 = r.last().out.phi;
  }
  const LinkStats st = host.stats();
  EXPECT_TRUE(st.link_up);
  EXPECT_EQ(st.side, ControlSide::host);
  // Rates and latencies are what the shared machine gives: printed, not asserted.
  EXPECT_GT(st.meas_rate_hz, 0);
  EXPECT_GT(st.cmd_rate_hz, 0);
  EXPECT_GT(st.rtt_ms, 0);
  EXPECT_EQ(st.crc_errors, 0u);
  EXPECT_GE(st.heartbeat_age_s, 0);
  std::printf("pty link: %.0f measurements/s, %.0f commands/s, rtt %.2f ms, p99 %.0f us\n",
              st.meas_rate_hz, st.cmd_rate_hz, st.rtt_ms, st.cmd_latency_p99_us);
  EXPECT_LT(r.last().out.phi, 0.3 * phi0);  // on its way to the goal (sim: 0.05 at 3 s)
  EXPECT_GT(phi0, 0.8);

  // Operator e-stop from another thread: the robot latches it within a few milliseconds.
  std::thread gui([&] { host.request_estop(true); });
  gui.join();
  for (int i = 0; i < 20; ++i) r.step();
  EXPECT_TRUE(robot.estopped());
  host.request_estop(false);
  for (int i = 0; i < 20; ++i) r.step();
  EXPECT_FALSE(robot.estopped());

  // Gains pushed at run time are acknowledged.
  ControllerConfig c = ctl.config();
  c.gains.k1 = 3.5;
  ASSERT_TRUE(host.push_params(c));
  for (int i = 0; i < 20 && !host.params_settled(); ++i) r.step();
  EXPECT_TRUE(host.params_settled());
  EXPECT_EQ(host.stats().params_acked, 1);
  EXPECT_EQ(robot.params().gains.k1, 3.5);
  c.gains.k0 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(host.push_params(c));

  // A non-finite command never reaches the wire: the robot gets the safe one.
  for (int i = 0; i < 3; ++i) {
    host.measure();
    host.advance(0.005, Command{std::nan(""), 0, 0, false}, nullptr);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  {
    std::lock_guard<std::mutex> lk(robot.mu);
    ASSERT_FALSE(robot.received.empty());
    EXPECT_TRUE(robot.received.back().brake);
    for (const Command& u : robot.received) {
      EXPECT_TRUE(std::isfinite(u.v1) && std::isfinite(u.v3) && std::isfinite(u.u2));
    }
  }

  // The robot goes silent: link lost within the 100 ms timeout (+ one poll), ESTOP sent,
  // commands stop; it comes back: the link is up again by itself.
  robot.silent = true;
  const auto t_silent = std::chrono::steady_clock::now();
  double lost_after = -1;
  while (lost_after < 0 && r.time() < 10) {
    r.step();
    if (!host.stats().link_up)
      lost_after =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t_silent).count();
  }
  EXPECT_GT(lost_after, 0.09);  // never before the 100 ms timeout; how late is printed
  EXPECT_EQ(host.stats().link_lost, 1);
  EXPECT_EQ(r.last().out.status, Status::invalid_measurement);
  EXPECT_TRUE(r.last().out.cmd.brake);
  bool said = false;
  for (const auto& line : host.take_log()) said |= line.find("link lost") != std::string::npos;
  EXPECT_TRUE(said);
  robot.silent = false;
  const auto t_back = std::chrono::steady_clock::now();
  while (!host.stats().link_up && r.time() < 15) r.step();
  const double back_after =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_back).count();
  EXPECT_TRUE(host.stats().link_up);
  std::printf("pty link: lost %.0f ms after the robot went silent, back %.0f ms after it spoke\n",
              lost_after * 1e3, back_after * 1e3);
  for (int i = 0; i < 40; ++i) r.step();
  EXPECT_FALSE(robot.estopped());  // the link-loss e-stop was released on reconnection
  EXPECT_EQ(r.last().out.status, Status::ok);
}

// A host that did not run for 300 ms (descheduled on a loaded machine, longer than the 100 ms
// timeout) while the robot kept sending finds the measurements waiting in the port and keeps
// the link: it reads its input before it judges the loss (docs/link.md, "A loaded host").
TEST(SerialBackend, AHostThatDidNotRunFindsTheWaitingMeasurements) {
  HostOverPty h;
  SerialBackend& host = h.host;
  Runner& r = h.r;
  ASSERT_TRUE(host.stats().port_open) << host.stats().error;
  while (!host.stats().link_up && r.time() < 10) r.step();
  ASSERT_TRUE(host.stats().link_up);
  for (int starved = 0; starved < 3; ++starved) {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the host does not run
    for (int i = 0; i < 20; ++i) r.step();
    EXPECT_EQ(host.stats().link_lost, 0) << "stop " << starved;
  }
  EXPECT_TRUE(host.stats().link_up);
  for (const auto& line : host.take_log())
    EXPECT_EQ(line.find("link lost"), std::string::npos) << line;
}

TEST(Replay, PlaysATraceBackAndSeeks) {
  Scene s =
      load_scene_file(PANSERVO_SOURCE_DIR "/tests/scenes/model_example.toml", {"sim.duration=1"});
  const std::string path = ::testing::TempDir() + "replay_src.csv";
  {
    Session sim(s);
    CsvTraceWriter w(path, sim.backend());
    sim.runner().add_sink(&w);
    sim.run_to_end();
    w.flush();
  }
  ReplayBackend rb(path, s.sensor);
  EXPECT_EQ(rb.rows(), 101u);
  EXPECT_NEAR(rb.row_period(), 0.01, 1e-9);
  EXPECT_EQ(std::string(rb.extra_name(0)), "rec_v1");
  rb.seek(0.5);
  EXPECT_EQ(rb.index_at(0.5), 50u);
  const ReplayRow& row = rb.row(50);
  const Measurement m = rb.measure();
  EXPECT_NEAR(m.y[0], row.y[0], 1e-9);
  EXPECT_TRUE(m.valid);
  // The controller on the replayed measurement gives the recorded command again.
  Controller ctl = make_controller(s);
  EXPECT_NEAR(ctl.evaluate(m).cmd.v1, row.v1, 1e-6);
  double ex[kMaxExtra];
  rb.extras(ex);
  EXPECT_EQ(ex[0], row.v1);
  rb.seek(99);
  EXPECT_TRUE(rb.at_end());

  // A trace cut mid-row (a crash) still replays up to the cut.
  {
    std::ifstream in(path);
    std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream cut(path + ".cut");
    cut << all.substr(0, all.size() - 40);
  }
  EXPECT_EQ(ReplayBackend(path + ".cut", s.sensor).rows(), 100u);
  // Not a trace: a clear message.
  {
    std::ofstream junk(path + ".junk");
    junk << "hello,world\n1,2\n";
  }
  try {
    ReplayBackend bad(path + ".junk", s.sensor);
    ADD_FAILURE() << "accepted a file that is not a trace";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a panservo trace"), std::string::npos);
  }
}

namespace {

// A trace of the model example, `seconds` long, with its times rewritten by `time_of(k)` for
// row k (as link records them: on the wall clock, on no grid).
std::string retimed_trace(const std::string& name, double seconds,
                          const std::function<double(int)>& time_of) {
  Scene s = load_scene_file(PANSERVO_SOURCE_DIR "/tests/scenes/model_example.toml",
                            {"sim.duration=" + std::to_string(seconds)});
  const std::string src = ::testing::TempDir() + name + "_src.csv",
                    path = ::testing::TempDir() + name + ".csv";
  {
    Session sim(s);
    CsvTraceWriter w(src, sim.backend());
    sim.runner().add_sink(&w);
    sim.run_to_end();
    w.flush();
  }
  std::ifstream in(src);
  std::ofstream out(path);
  std::string line;
  std::getline(in, line);
  out << line << "\n";
  char t[32];
  for (int k = 0; std::getline(in, line); ++k) {
    std::snprintf(t, sizeof t, "%.10g", time_of(k));
    out << t << line.substr(line.find(',')) << "\n";
  }
  return path;
}

}  // namespace

// A trace recorded by link has rows on the wall clock, every 0.0100081 s say, not on the
// sim.sample_every grid: it replays with the tick of which sample_every is a whole multiple
// nearest its spacing, to its end.
TEST(Replay, ReplaysATraceRecordedOffTheGrid) {
  const std::string path =
      retimed_trace("replay_link", 2, [](int k) { return 0.0100081 * k + 1e-5 * std::sin(k); });
  Scene s = load_scene_file(PANSERVO_SOURCE_DIR "/tests/scenes/model_example.toml", {});
  Session replay(s, "replay:" + path);
  EXPECT_NEAR(replay.control_dt(), 0.01, 1e-15);
  CsvTraceWriter w(path + ".out", replay.backend());
  replay.runner().add_sink(&w);
  replay.run_to_end();
  w.flush();
  const TraceFile out = read_trace_csv(path + ".out");
  const double end = 0.0100081 * 200 + 1e-5 * std::sin(200.0);
  ASSERT_GT(out.rows.size(), 150u);
  EXPECT_NEAR(out.rows.back()[0], end, 0.01);  // ends with the recording
  // Each tick replays the recorded row at or before it: its y and its recorded command.
  const TraceFile in = read_trace_csv(path);
  const int t = out.column("t"), y2 = out.column("y2"), rec = out.column("rec_v1");
  const int in_t = in.column("t"), in_y2 = in.column("y2"), in_v1 = in.column("v1");
  std::size_t k = 0;
  for (const std::vector<double>& row : out.rows) {
    while (k + 1 < in.rows.size() && in.rows[k + 1][in_t] <= row[t] + 1e-9) ++k;
    EXPECT_NEAR(row[y2], in.rows[k][in_y2], 1e-9) << "t = " << row[t];
    EXPECT_NEAR(row[rec], in.rows[k][in_v1], 1e-9) << "t = " << row[t];
  }
}

// Rows 1e-9 s apart: the replay ticks at most every ReplayBackend::kMinPeriod, so it ends
// after a bounded number of ticks instead of hanging.
TEST(Replay, RowsANanosecondApartAreBounded) {
  const std::string path = retimed_trace("replay_ns", 1, [](int k) { return 1e-9 * k; });
  Scene s = load_scene_file(PANSERVO_SOURCE_DIR "/tests/scenes/model_example.toml", {});
  Session replay(s, "replay:" + path);
  EXPECT_GE(replay.control_dt(), ReplayBackend::kMinPeriod * (1 - 1e-12));
  replay.run_to_end();
  EXPECT_LE(replay.runner().stats().ticks, 10);
}

// A replay reads what it needs: a 1 s replay of a 5 s trace holds 1 s of rows; a line longer
// than kMaxLine (a file with no newline) is refused with its line, not read whole.
TEST(Replay, ReadsWhatItNeedsAndBoundsLines) {
  const std::string path = retimed_trace("replay_long", 5, [](int k) { return 0.01 * k; });
  const SensorModel m = SensorModel::from_degrees(1, 45);
  EXPECT_EQ(ReplayBackend(path, m).rows(), 501u);
  EXPECT_LE(ReplayBackend(path, m, 1.0).rows(), 102u);
  const std::string big = ::testing::TempDir() + "replay_noline.csv";
  {
    std::ifstream in(path);
    std::string header;
    std::getline(in, header);
    std::ofstream out(big);
    out << header << "\n" << std::string(8 << 20, '1');  // 8 MB, no newline
  }
  try {
    ReplayBackend bad(big, m);
    ADD_FAILURE() << "read a line of 8 MB";
  } catch (const TraceError& e) {
    EXPECT_NE(std::string(e.what()).find(":2: a line longer than 65536 characters"),
              std::string::npos)
        << e.what();
  }
}

namespace panservo::serial {
namespace {

// PARAMS follows the parameter table: its schema is the one robots in the field speak, and every
// table entry with the flag kWire crosses the link, and is refused outside its range.
TEST(ParamsWire, SchemaIsTheTablesAndUnchanged) {
  EXPECT_EQ(link_schema(),
            std::string(wire::kSchemaHead) +
                "PARAMS=f32 k0,f32 k1,f32 eps_angle,f32 kp,f32 kd,u8 orientation,u8 graph_error,"
                "u8 angle,u8 reserved" +
                wire::kSchemaTail);
  // docs/protocol.md quotes this value; a layout change must change both.
  EXPECT_EQ(link_schema_hash(), 0x28B19AC7u);
  EXPECT_EQ(params_layout().size(), 24u);
}

TEST(ParamsWire, EveryTableEntryCrossesTheLink) {
  ASSERT_FALSE(wire_params().empty());
  for (const Param<SceneConfig>* p : wire_params()) {
    const ParamInfo& i = p->info;
    SceneConfig sc;
    const double v = i.type == ParamType::choice ? (p->get(sc) == 0 ? 1 : 0) : p->get(sc) * 1.5;
    p->set(sc, v);
    wire::Encoder e;
    std::uint8_t b[wire::kMaxWire];
    const std::size_t n = e.encode(to_wire(sc.controller), b);
    wire::Parser parser;
    const wire::Frame* f = nullptr;
    for (std::size_t k = 0; k < n; ++k)
      if (parser.push(b[k])) f = &parser.frame();
    ASSERT_NE(f, nullptr) << i.key;
    wire::Params back = params_message();
    ASSERT_TRUE(decode(*f, back)) << i.key;
    ASSERT_TRUE(params_valid(back)) << i.key;
    SceneConfig got;
    got.controller = from_wire(back);
    EXPECT_NEAR(p->get(got), v, 1e-6 * std::abs(v)) << i.key;
    // Outside its range: refused.
    if (i.type != ParamType::choice && std::isfinite(i.range.lo)) {
      p->set(sc, i.range.lo - 1);
      EXPECT_FALSE(params_valid(to_wire(sc.controller))) << i.key;
    }
  }
}

}  // namespace
}  // namespace panservo::serial
