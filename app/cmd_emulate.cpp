// panservo emulate: the robot's side of the serial link, with a simulated robot in real time
// standing in for the hardware (docs/link.md). The protocol side is panservo_robot_link, the
// library a robot's own program would use; the plant comes from the scene's sim.plant.
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "command.hpp"
#include "panservo/core/params.hpp"
#include "panservo/scene/backends.hpp"
#include "panservo/scene/trace.hpp"
#include "panservo/serial/link_config.hpp"
#include "panservo/serial/posix_serial.hpp"
#include "panservo/serial/robot_link.hpp"
#include "panservo/serial/trace_file.hpp"
#include "scene_options.hpp"

namespace panservo {

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

struct EmulateOptions {
  std::string port;
  long baud = 115200;
  bool onboard = false;
  double rate = 0;  // 0: the scene's link.rate, else 200 Hz
  double duration = 0;
  double watchdog = 0;  // 0: the scene's link.watchdog, else 0.2 s
  std::string trace;
};

class PortSink final : public serial::ByteSink {
 public:
  explicit PortSink(serial::PosixSerial& p) : p_(p) {}
  void write(const std::uint8_t* d, std::size_t n) override {
    if (p_.is_open()) p_.write(d, n);
  }

 private:
  serial::PosixSerial& p_;
};

void say(const char* fmt, double t, const std::string& what) {
  std::printf(fmt, t, what.c_str());
  std::fflush(stdout);
}

// Seconds since the start.
class Wall {
 public:
  double now() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

// The robot's own trace: the trace table's columns for what it knows (docs/trace.md), then
// its link state; a row every 10 ms.
class EmulateTrace {
 public:
  explicit EmulateTrace(const std::string& path) {
    for (const char* name : {"t", "p1", "p2", "theta", "alpha", "u1", "alphadot", "v1", "v3", "u2"})
      state_cols_.push_back(find_trace_column(name));
    valid_col_[0] = find_trace_column("valid");
    if (path.empty()) return;
    if (!file_.open(path)) throw std::runtime_error(path + ": cannot write the trace");
    std::string head;
    for (const TraceColumn* c : state_cols_) head += std::string(c->name) + ",";
    head += "brake,estop,watchdog,session,valid,cmd_age\n";
    std::fputs(head.c_str(), file_.file());
  }

  // A row when one is due: false when writing failed (a full disk), which stops the robot with
  // a message: a trace cut short is never taken for a whole one.
  bool write(double t, RobotBackend& robot, const Command& applied, const serial::RobotLink& link) {
    if (!file_.is_open() || t < next_row_) return true;
    std::FILE* tf = file_.file();
    const double since = link.last_command_at();
    Sample row;
    row.t = t;
    row.x = robot.state();
    row.out.cmd = applied;
    row.valid = robot.measure().valid;
    write_trace_columns(tf, state_cols_, row);
    std::fprintf(tf, ",%d,%d,%d,%d,", applied.brake ? 1 : 0, link.estopped() ? 1 : 0,
                 link.braking_for_watchdog() ? 1 : 0, link.host_session() ? 1 : 0);
    write_trace_columns(tf, valid_col_, row);
    if (since < 0)
      std::fputs(",nan\n", tf);
    else
      std::fprintf(tf, ",%.6f\n", t - since);
    next_row_ = t + 0.01;
    return file_.flush_every(t, 0.05);
  }

  // Why writing the trace failed, or empty.
  std::string close() { return file_.close(); }

 private:
  std::vector<const TraceColumn*> state_cols_;
  const TraceColumn* valid_col_[1] = {nullptr};
  serial::TraceFile file_;
  double next_row_ = 0;
};

// The PARAMS the host sent, as key=value for the log.
std::string params_text(const serial::RobotLink& link) {
  SceneConfig sc;
  sc.controller = link.params();
  std::string b;
  for (const Param<SceneConfig>* p : wire_params()) {
    const std::string_view key = p->info.name();
    char v[32];
    std::snprintf(v, sizeof v, "%g", p->get(sc));
    b += (b.empty() ? "" : " ") + std::string(key) + "=" + v;
  }
  return b;
}

// What the link reported since the last call, one line each.
void log_events(serial::RobotLink& link, double t, double watchdog) {
  const unsigned ev = link.take_events();
  if (ev == 0) return;
  const std::string params =
      (ev & static_cast<unsigned>(serial::RobotEvent::params)) != 0 ? params_text(link) : "";
  const serial::EventLine l{"emulate", t, watchdog, link.last_estop_reason(), params.c_str()};
  char line[512];
  for (const serial::RobotEvent e : serial::kLoggedEvents)
    if ((ev & static_cast<unsigned>(e)) != 0) {
      serial::format_event_line(line, sizeof line, e, l);
      std::fputs(line, stdout);
    }
  std::fflush(stdout);
}

// The robot in real time on the port: it reads what the host sent, steps the plant on its
// control period, measures on the link's period, and writes its trace.
class Emulator {
 public:
  Emulator(serial::PosixSerial& port, serial::RobotLink& link, RobotBackend& robot, double dt,
           double rate, EmulateTrace& trace)
      : port_(port), link_(link), robot_(robot), dt_(dt), period_(1.0 / rate), trace_(trace) {}

  // Runs until a signal, `duration` (> 0) or a failed trace.
  void serve(double duration, double watchdog) {
    while (!g_stop && (duration <= 0 || wall_.now() < duration)) {
      wait_for_input();
      const double t = wall_.now();
      advance(t);
      link_.poll(t);
      log_events(link_, t, watchdog);
      if (!trace_.write(t, robot_, applied_, link_)) break;
    }
  }
  double now() const { return wall_.now(); }

 private:
  // Reads the port until the next step or measurement is due, reopening a port that failed.
  void wait_for_input() {
    const double t = wall_.now();
    if (!port_.is_open() && t - last_reopen_ > 0.2) {
      last_reopen_ = t;
      if (port_.open()) say("emulate: t=%.3f port %s open again\n", t, port_.describe());
    }
    // Waits in microseconds: at 500 Hz a millisecond timeout would make the period jitter by
    // half of itself.
    const double wake = std::min(next_step_, next_pub_);
    const long us = std::max(0L, static_cast<long>(std::ceil((wake - t) * 1e6)));
    const int ms = static_cast<int>((us + 999) / 1000);
    if (port_.is_open()) {
      const long n = port_.read_us(buf_, sizeof buf_, us);
      if (n > 0) link_.receive(buf_, static_cast<std::size_t>(n), wall_.now());
      if (n < 0) say("emulate: t=%.3f port failed: %s; retrying\n", wall_.now(), port_.error());
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(std::max(ms, 1)));
    }
  }

  // The plant's steps due by `t`, and the measurement when due.
  void advance(double t) {
    if (t - next_step_ > 0.25) next_step_ = t;  // fell far behind (suspended): do not race
    while (next_step_ <= t) {
      applied_ = link_.command(next_step_);
      robot_.advance(dt_, applied_, nullptr);
      next_step_ += dt_;
    }
    if (next_pub_ <= t) {
      Measurement m = robot_.measure();
      m.t = t;
      const BodyState x = robot_.state();
      const double thetadot = t > prev_t_ ? (x.theta - prev_theta_) / (t - prev_t_) : 0.0;
      prev_theta_ = x.theta;
      prev_t_ = t;
      applied_ = link_.control(m, thetadot, x, t);
      // On the period's grid; when this one went out more than a period late (the machine was
      // busy), the missed slots are skipped rather than sent back to back, as a robot's timer
      // would.
      next_pub_ += period_;
      if (next_pub_ <= t) next_pub_ = t + period_;
    }
  }

  serial::PosixSerial& port_;
  serial::RobotLink& link_;
  RobotBackend& robot_;
  const double dt_, period_;
  EmulateTrace& trace_;
  Wall wall_;
  double next_step_ = 0, next_pub_ = 0, last_reopen_ = 0;
  double prev_theta_ = robot_.state().theta, prev_t_ = 0;
  Command applied_ = Controller::safe_command();
  std::uint8_t buf_[512];
};

int run_emulate(const SceneOptions& so, const EmulateOptions& o) {
  const Scene scene = so.load();
  const BackendInfo* info = find_backend(scene.sim.plant.substr(0, scene.sim.plant.find(':')));
  if (info && info->kind != BackendKind::simulation)
    throw std::invalid_argument("emulate needs a simulated plant; the scene's sim.plant is '" +
                                scene.sim.plant + "'");
  BackendInstance plant = make_backend(scene);
  Controller controller = make_controller(scene);

  const serial::LinkSceneConfig& lc = serial::link_config(scene);
  const double rate = o.rate > 0 ? o.rate : lc.rate;
  const double watchdog = o.watchdog > 0 ? o.watchdog : lc.watchdog;
  if (!serial::baud_supported(o.baud))
    throw std::invalid_argument("--baud " + std::to_string(o.baud) + " is not a supported rate");
  serial::PosixSerial port(o.port, o.baud);
  // A port missing or not a terminal at the start is a mistake in the command (exit 2).
  if (!port.open()) throw std::invalid_argument(port.error());
  PortSink sink(port);

  serial::RobotLinkConfig cfg;
  cfg.watchdog = watchdog;
  cfg.period = 1.0 / rate;
  cfg.onboard = o.onboard;
  cfg.telemetry_every = lc.telemetry_every >= 1
                            ? lc.telemetry_every
                            : std::max(1, static_cast<int>(std::lround(rate / 50.0)));
  serial::RobotLink link(cfg, sink, &controller);
  EmulateTrace trace(o.trace);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  Emulator emulator(port, link, *plant.backend, plant.control_dt, rate, trace);

  std::printf("emulate: %s robot on %s, %.0f Hz, watchdog %.0f ms, %s control\n",
              plant.backend->name(), port.describe().c_str(), rate, watchdog * 1e3,
              o.onboard ? "onboard" : "host");
  std::fflush(stdout);
  emulator.serve(o.duration, watchdog);

  const std::string trace_error = trace.close();
  char done[640];
  serial::format_done_line(done, sizeof done, {.who = "emulate", .t = emulator.now()}, link.stats(),
                           plant.backend->state());
  std::fputs(done, stdout);
  if (!trace_error.empty()) {
    std::fprintf(stderr, "panservo emulate: writing the trace %s failed: %s\n", o.trace.c_str(),
                 trace_error.c_str());
    return kExitRuntime;
  }
  return kExitOk;
}

const Subcommand emulate_command(
    "emulate",
    "Be the robot on a serial port: a simulated robot in real time speaking the link protocol "
    "(docs/link.md)",
    [](CLI::App& sub) {
      auto so = std::make_shared<SceneOptions>();
      auto o = std::make_shared<EmulateOptions>();
      sub.add_option("--port", o->port, "Serial device to serve, e.g. /dev/ttyUSB0 or /dev/pts/3")
          ->required()
          ->type_name("PATH");
      sub.add_option("--baud", o->baud, "Baud rate (default 115200)");
      so->add_to(sub);
      sub.add_flag("--onboard", o->onboard,
                   "Run the controller on the robot side; send TELEMETRY, accept PARAMS");
      // The ranges of link.rate and link.watchdog (panservo params).
      sub.add_option("--rate", o->rate, "Measurement rate [Hz] (default: link.rate or 200)")
          ->check(finite_in(0, 1e5, true));
      sub.add_option("--duration", o->duration,
                     "Stop after this many seconds (default: run "
                     "until SIGINT/SIGTERM)")
          ->check(finite_in(0, 1e6));
      sub.add_option("--watchdog", o->watchdog,
                     "Brake when no valid command came for this long [s] (default: "
                     "link.watchdog or 0.2)")
          ->check(finite_in(0, 60, true));
      sub.add_option("--trace", o->trace, "Write the robot's true state as CSV (docs/link.md)")
          ->type_name("OUT.csv");
      return [=] { return run_emulate(*so, *o); };
    });

}  // namespace

}  // namespace panservo
