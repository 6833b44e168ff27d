// panservo emulate: the robot's side of the serial link, with a simulated robot in real time
// standing in for the hardware (docs/link.md). The protocol side is panservo_robot_link, the
// library a robot's own program would use; the plant comes from the scene's sim.plant.
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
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

  // The robot's own trace: the trace table's columns for what it knows (docs/trace.md), then
  // its link state.
  std::vector<const TraceColumn*> state_cols;
  for (const char* name : {"t", "p1", "p2", "theta", "alpha", "u1", "alphadot", "v1", "v3", "u2"})
    state_cols.push_back(find_trace_column(name));
  const TraceColumn* const valid_col[] = {find_trace_column("valid")};
  std::FILE* tf = nullptr;
  if (!o.trace.empty()) {
    tf = std::fopen(o.trace.c_str(), "w");
    if (!tf) throw std::runtime_error(o.trace + ": cannot write the trace");
    std::string head;
    for (const TraceColumn* c : state_cols) head += std::string(c->name) + ",";
    head += "brake,estop,watchdog,session,valid,cmd_age\n";
    std::fputs(head.c_str(), tf);
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  const auto t0 = std::chrono::steady_clock::now();
  auto now = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };

  std::printf("emulate: %s robot on %s, %.0f Hz, watchdog %.0f ms, %s control\n",
              plant.backend->name(), port.describe().c_str(), rate, watchdog * 1e3,
              o.onboard ? "onboard" : "host");
  std::fflush(stdout);

  RobotBackend& robot = *plant.backend;
  const double dt = plant.control_dt, period = 1.0 / rate;
  double next_step = 0, next_pub = 0, next_row = 0, last_flush = 0, last_reopen = 0;
  double prev_theta = robot.state().theta, prev_t = 0;
  Command applied = Controller::safe_command();
  std::string trace_error;  // why writing the trace failed
  std::uint8_t buf[512];
  while (!g_stop && (o.duration <= 0 || now() < o.duration)) {
    double t = now();
    if (!port.is_open() && t - last_reopen > 0.2) {
      last_reopen = t;
      if (port.open()) say("emulate: t=%.3f port %s open again\n", t, port.describe());
    }
    // Waits in microseconds: at 500 Hz a millisecond timeout would make the period jitter by
    // half of itself.
    const double wake = std::min(next_step, next_pub);
    const long us = std::max(0L, static_cast<long>(std::ceil((wake - t) * 1e6)));
    const int ms = static_cast<int>((us + 999) / 1000);
    if (port.is_open()) {
      const long n = port.read_us(buf, sizeof buf, us);
      if (n > 0) link.receive(buf, static_cast<std::size_t>(n), now());
      if (n < 0) say("emulate: t=%.3f port failed: %s; retrying\n", now(), port.error());
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(std::max(ms, 1)));
    }
    t = now();
    if (t - next_step > 0.25) next_step = t;  // fell far behind (suspended): do not race
    while (next_step <= t) {
      applied = link.command(next_step);
      robot.advance(dt, applied, nullptr);
      next_step += dt;
    }
    if (next_pub <= t) {
      Measurement m = robot.measure();
      m.t = t;
      const BodyState x = robot.state();
      const double thetadot = t > prev_t ? (x.theta - prev_theta) / (t - prev_t) : 0.0;
      prev_theta = x.theta;
      prev_t = t;
      applied = link.control(m, thetadot, x, t);
      // On the period's grid; when this one went out more than a period late (the machine was
      // busy), the missed slots are skipped rather than sent back to back, as a robot's timer
      // would.
      next_pub += period;
      if (next_pub <= t) next_pub = t + period;
    }
    link.poll(t);
    const unsigned ev = link.take_events();
    using E = serial::RobotEvent;
    auto has = [ev](E e) { return (ev & static_cast<unsigned>(e)) != 0; };
    if (has(E::session_opened)) say("emulate: t=%.3f host session opened%s\n", t, "");
    if (has(E::session_closed)) say("emulate: t=%.3f host session closed (host silent)%s\n", t, "");
    if (has(E::watchdog))
      say("emulate: t=%.3f watchdog: no valid command for %s, braking to a stop\n", t,
          std::to_string(static_cast<int>(watchdog * 1e3)) + " ms");
    if (has(E::estop_engaged)) {
      const auto r = link.last_estop_reason();
      say("emulate: t=%.3f ESTOP engaged (%s)\n", t,
          r == wire::EstopReason::link_lost   ? "host lost the link"
          : r == wire::EstopReason::host_exit ? "host exit"
                                              : "operator");
    }
    if (has(E::estop_released)) say("emulate: t=%.3f ESTOP released%s\n", t, "");
    if (has(E::schema_mismatch))
      say("emulate: t=%.3f refused a host HELLO of another protocol or schema%s\n", t, "");
    if (has(E::params)) {
      SceneConfig sc;
      sc.controller = link.params();
      std::string b;
      for (const Param<SceneConfig>* p : wire_params()) {
        const std::string_view key = p->info.name();
        char v[32];
        std::snprintf(v, sizeof v, "%g", p->get(sc));
        b += (b.empty() ? "" : " ") + std::string(key) + "=" + v;
      }
      say("emulate: t=%.3f PARAMS accepted: %s\n", t, b.c_str());
    }
    if (tf && t >= next_row) {
      const double since = link.last_command_at();
      Sample row;
      row.t = t;
      row.x = robot.state();
      row.out.cmd = applied;
      row.valid = robot.measure().valid;
      write_trace_columns(tf, state_cols, row);
      std::fprintf(tf, ",%d,%d,%d,%d,", applied.brake ? 1 : 0, link.estopped() ? 1 : 0,
                   link.braking_for_watchdog() ? 1 : 0, link.host_session() ? 1 : 0);
      write_trace_columns(tf, valid_col, row);
      if (since < 0)
        std::fputs(",nan\n", tf);
      else
        std::fprintf(tf, ",%.6f\n", t - since);
      next_row = t + 0.01;
      if (t - last_flush >= 0.05) {
        // A write that failed (a full disk) stops the robot with a message: a trace cut short
        // is never taken for a whole one.
        if (std::fflush(tf) != 0 || std::ferror(tf)) {
          trace_error = std::strerror(errno);
          break;
        }
        last_flush = t;
      }
    }
  }
  if (tf) {
    const bool flushed = std::fflush(tf) == 0 && !std::ferror(tf);
    if (!flushed && trace_error.empty()) trace_error = std::strerror(errno);
    if (std::fclose(tf) != 0 && trace_error.empty()) trace_error = std::strerror(errno);
  }
  const serial::RobotLinkStats& st = link.stats();
  const BodyState x = robot.state();
  std::printf(
      "emulate: done at t=%.3f | commands %llu (stale %llu) | measurements %llu | telemetry %llu "
      "| watchdog trips %llu | estops %llu | params %llu | crc errors %llu | final p=(%.4f, "
      "%.4f) alpha %.4f u1 %.4f\n",
      now(), static_cast<unsigned long long>(st.commands),
      static_cast<unsigned long long>(st.stale_commands),
      static_cast<unsigned long long>(st.measurements),
      static_cast<unsigned long long>(st.telemetry),
      static_cast<unsigned long long>(st.watchdog_trips),
      static_cast<unsigned long long>(st.estops),
      static_cast<unsigned long long>(st.params_accepted),
      static_cast<unsigned long long>(st.parser.crc_errors), x.p1, x.p2, x.alpha, x.u1);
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
