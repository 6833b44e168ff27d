// panservo-robotd: the reference robot program for an embedded Linux computer (docs/robot.md).
// panservo_robot on a serial port, with the hardware given by --hardware: "sim", the core's
// ideal plant in real time, is the one this program has; a robot's own program puts its
// drivers behind panservo::robot::Hardware instead. Its parameters are the compiled-in default
// scene's until the host's PARAMS change them.
#include <poll.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "panservo/robot/robot.hpp"
#include "panservo/robot/sim_hardware.hpp"
#include "panservo/serial/posix_serial.hpp"
#include "panservo/serial/trace_file.hpp"

namespace {

using namespace panservo;
using namespace panservo::robot;

constexpr int kExitOk = 0, kExitRuntime = 1, kExitUsage = 2;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

const char kUsage[] =
    "usage: panservo-robotd --port PATH --hardware sim [--baud N] [--onboard] [--rate HZ]\n"
    "                       [--watchdog S] [--duration S] [--start P1,P2,THETA,ALPHA]\n"
    "                       [--trace OUT.csv]\n"
    "The robot's side of the panservo serial link (docs/robot.md): measurements out, commands\n"
    "in (or, with --onboard, the controller here and TELEMETRY out); the watchdog brakes when\n"
    "no valid command came for --watchdog seconds.\n"
    "  --port PATH        serial device, e.g. /dev/ttyS1, /dev/ttyUSB0 or a pseudo-terminal\n"
    "  --hardware sim     the simulated robot (the ideal plant, eqs. 1-4), the one this program\n"
    "                     has\n"
    "  --baud N           baud rate, 9600 ... 4000000 (default 115200)\n"
    "  --onboard          run the controller on the robot; the host monitors, sends PARAMS\n"
    "  --rate HZ          control ticks per second (default 200)\n"
    "  --watchdog S       brake after this long without a valid command (default 0.2)\n"
    "  --duration S       stop after this many seconds (default: until SIGINT/SIGTERM)\n"
    "  --start ...        the simulated robot's start (default: the default scene's)\n"
    "  --trace OUT.csv    one row per control tick: measurement, gains, command (%.17g)\n";

struct Options {
  std::string port, hardware, trace;
  long baud = 115200;
  bool onboard = false;
  double rate = 200, watchdog = 0.2, duration = 0;
  BodyState start{0.8, -3.5, 1.5708, 0.25, 0, 0};  // assets/scenes/default.toml [initial]
};

int usage_error(const std::string& what) {
  std::fprintf(stderr, "panservo-robotd: %s\n%s", what.c_str(), kUsage);
  return kExitUsage;
}

// A finite number in [lo, hi] (lo excluded when open), or false.
bool parse_number(const char* s, double lo, double hi, bool lo_open, double& out) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  if (end == s || *end || errno == ERANGE || !std::isfinite(v)) return false;
  if (lo_open ? v <= lo : v < lo) return false;
  if (v > hi) return false;
  out = v;
  return true;
}

// Parses argv into o; an error message, or empty.
std::string parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    auto number = [&](double lo, double hi, bool lo_open, double& out) -> std::string {
      const char* v = value();
      if (!v) return a + " needs a value";
      if (!parse_number(v, lo, hi, lo_open, out))
        return a + " " + v + ": not a number in " + (lo_open ? "(" : "[") + std::to_string(lo) +
               ", " + std::to_string(hi) + "]";
      return {};
    };
    std::string err;
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      std::exit(kExitOk);
    } else if (a == "--port") {
      const char* v = value();
      if (!v) return "--port needs a path";
      o.port = v;
    } else if (a == "--hardware") {
      const char* v = value();
      if (!v) return "--hardware needs a name";
      o.hardware = v;
      if (o.hardware != "sim")
        return "--hardware " + o.hardware +
               ": this program has only \"sim\" (a robot's own program implements "
               "panservo::robot::Hardware, docs/robot.md)";
    } else if (a == "--baud") {
      double b = 0;
      err = number(1, 1e8, false, b);
      if (err.empty() && (b != std::floor(b) || !serial::baud_supported(static_cast<long>(b))))
        err = std::string("--baud ") + argv[i] + ": not a supported rate (9600 ... 4000000)";
      o.baud = static_cast<long>(b);
    } else if (a == "--onboard") {
      o.onboard = true;
    } else if (a == "--rate") {
      err = number(0, 1e5, true, o.rate);
    } else if (a == "--watchdog") {
      err = number(0, 60, true, o.watchdog);
    } else if (a == "--duration") {
      err = number(0, 1e6, false, o.duration);
    } else if (a == "--start") {
      const char* v = value();
      if (!v) return "--start needs P1,P2,THETA,ALPHA";
      BodyState s;
      char tail = 0;
      if (std::sscanf(v, "%lf,%lf,%lf,%lf%c", &s.p1, &s.p2, &s.theta, &s.alpha, &tail) != 4 ||
          !std::isfinite(s.p1 + s.p2 + s.theta + s.alpha))
        return std::string("--start ") + v + ": four finite numbers P1,P2,THETA,ALPHA";
      o.start = s;
    } else if (a == "--trace") {
      const char* v = value();
      if (!v) return "--trace needs a file";
      o.trace = v;
    } else {
      return "unknown argument " + a;
    }
    if (!err.empty()) return err;
  }
  if (o.port.empty()) return "--port is required";
  if (o.hardware.empty()) return "--hardware is required (sim)";
  return {};
}

class SteadyClock final : public Clock {
 public:
  double now() noexcept override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

// The port as the robot's Transport. wait() blocks for input up to a deadline; what it read is
// handed out by the next read().
class PortTransport final : public Transport {
 public:
  explicit PortTransport(serial::PosixSerial& p) : port_(p) {}
  long read(std::uint8_t* buf, std::size_t n) noexcept override {
    if (off_ < len_) {
      const std::size_t k = std::min(n, len_ - off_);
      std::memcpy(buf, pending_ + off_, k);
      off_ += k;
      return static_cast<long>(k);
    }
    if (!port_.is_open()) return 0;
    return port_.read_us(buf, n, 0);
  }
  bool write(const std::uint8_t* data, std::size_t n) noexcept override {
    return port_.is_open() && port_.write(data, n) == static_cast<long>(n);
  }
  // Waits up to us microseconds for input: true when some arrived.
  bool wait(long us) {
    if (off_ < len_) return true;
    off_ = len_ = 0;
    const long n = port_.read_us(pending_, sizeof pending_, us);
    if (n > 0) len_ = static_cast<std::size_t>(n);
    return n > 0;
  }

 private:
  serial::PosixSerial& port_;
  std::uint8_t pending_[512];
  std::size_t len_ = 0, off_ = 0;
};

void say(const char* fmt, double t, const char* what = "") {
  std::printf(fmt, t, what);
  std::fflush(stdout);
}

void log_events(const Robot& robot, unsigned ev, double t, double watchdog) {
  if (ev == 0) return;
  const Gains& g = robot.params().gains;
  char params[160], line[256];
  std::snprintf(params, sizeof params, "k0=%g k1=%g eps_angle=%g kp=%g kd=%g", g.k0, g.k1,
                g.eps_angle, g.kp, g.kd);
  const serial::EventLine l{"robotd", t, watchdog, robot.last_estop_reason(), params};
  for (const serial::RobotEvent e : serial::kLoggedEvents)
    if ((ev & static_cast<unsigned>(e)) != 0) {
      serial::format_event_line(line, sizeof line, e, l);
      std::fputs(line, stdout);
    }
  std::fflush(stdout);
}

const char kTraceHead[] =
    "t,y0,y1,y2,ydot0,ydot1,ydot2,theta,valid,k0,k1,eps_angle,kp,kd,orientation,graph_error,"
    "angle,status,ctl_v1,ctl_v3,ctl_u2,v1,v3,u2,brake,session,estop,watchdog,p1,p2,alpha,u1,"
    "alphadot,cmd_age\n";

// One trace row: what the controller saw and gave, the command applied, the true state, the
// age of the last valid COMMAND.
bool write_row(std::FILE* f, const Robot& r, const SimHardware& hw) {
  const Measurement& m = r.last_measurement();
  const ControllerConfig& c = r.params();
  const ControllerOutput& o = r.last_output();
  const Command& a = r.last_command();
  const BodyState x = hw.state();
  const bool ob = r.onboard();
  const double na = std::nan("");
  std::fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,", m.t, m.y[0], m.y[1],
               m.y[2], m.ydot[0], m.ydot[1], m.ydot[2], m.theta, m.valid ? 1 : 0);
  std::fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g,%d,%d,%d,", c.gains.k0, c.gains.k1,
               c.gains.eps_angle, c.gains.kp, c.gains.kd, static_cast<int>(c.orientation),
               static_cast<int>(c.graph_error), static_cast<int>(c.angle));
  std::fprintf(f, "%d,%.17g,%.17g,%.17g,", ob ? static_cast<int>(o.status) : -1, ob ? o.cmd.v1 : na,
               ob ? o.cmd.v3 : na, ob ? o.cmd.u2 : na);
  std::fprintf(f, "%.17g,%.17g,%.17g,%d,%d,%d,%d,", a.v1, a.v3, a.u2, a.brake ? 1 : 0,
               r.host_session() ? 1 : 0, r.estopped() ? 1 : 0, r.braking_for_watchdog() ? 1 : 0);
  const double since = r.last_command_at();
  return std::fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", x.p1, x.p2, x.alpha, x.u1,
                      x.alphadot, since < 0 ? na : m.t - since) > 0;
}

int run(const Options& o) {
  serial::PosixSerial port(o.port, o.baud);
  // A port missing or not a terminal at the start is a mistake in the command (exit 2).
  if (!port.open()) {
    std::fprintf(stderr, "panservo-robotd: %s\n", port.error().c_str());
    return kExitUsage;
  }
  serial::TraceFile trace;
  if (!o.trace.empty()) {
    if (!trace.open(o.trace)) {
      std::fprintf(stderr, "panservo-robotd: %s: cannot write the trace: %s\n", o.trace.c_str(),
                   std::strerror(errno));
      return kExitUsage;
    }
    std::fputs(kTraceHead, trace.file());
  }

  RobotConfig cfg = RobotConfig::defaults();
  cfg.link.period = 1.0 / o.rate;
  cfg.link.watchdog = o.watchdog;
  cfg.link.onboard = o.onboard;
  cfg.link.telemetry_every = std::max(1, static_cast<int>(std::lround(o.rate / 50.0)));
  SteadyClock clock;
  PortTransport transport(port);
  SimHardware hw(clock, cfg.sensor, o.start);
  Robot robot(cfg, transport, clock, hw);
  if (robot.error()) {
    std::fprintf(stderr, "panservo-robotd: %s\n", robot.error());
    return kExitUsage;
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  std::printf("robotd: sim robot on %s, %.0f Hz, watchdog %.0f ms, %s control\n",
              port.describe().c_str(), o.rate, o.watchdog * 1e3, o.onboard ? "onboard" : "host");
  std::fflush(stdout);

  const double period = 1.0 / o.rate;
  double next_tick = 0, last_reopen = 0;
  while (!g_stop && (o.duration <= 0 || clock.now() < o.duration)) {
    double t = clock.now();
    if (!port.is_open() && t - last_reopen > 0.2) {
      last_reopen = t;
      if (port.open()) say("robotd: t=%.3f port %s open again\n", t, port.describe().c_str());
    }
    if (port.is_open()) {
      const long us = std::max(0L, static_cast<long>(std::ceil((next_tick - t) * 1e6)));
      if (transport.wait(us)) robot.service();  // a COMMAND is applied when it arrives
      if (!port.is_open())
        say("robotd: t=%.3f port failed: %s; retrying\n", clock.now(), port.error().c_str());
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      robot.service();  // the watchdog brakes with no line
    }
    t = clock.now();
    if (t >= next_tick) {
      robot.step();
      // On the period's grid; ticks missed while the machine was busy are skipped.
      next_tick += period;
      if (next_tick <= t) next_tick = t + period;
      if (trace.is_open() && trace.ok()) {
        if (!write_row(trace.file(), robot, hw)) trace.failed();
        trace.flush_every(t, 0.05);
        if (!trace.ok()) break;
      }
    }
    log_events(robot, robot.take_events(), t, o.watchdog);
  }
  hw.apply(Controller::safe_command());  // leave the motors braking
  const std::string trace_error = trace.close();
  char done[640];
  serial::format_done_line(done, sizeof done,
                           {.who = "robotd",
                            .t = clock.now(),
                            .steps = static_cast<long long>(robot.stats().steps),
                            .refusals = true},
                           robot.link_stats(), hw.state());
  std::fputs(done, stdout);
  std::fflush(stdout);
  if (!trace_error.empty()) {
    std::fprintf(stderr, "panservo-robotd: writing the trace %s failed: %s\n", o.trace.c_str(),
                 trace_error.c_str());
    return kExitRuntime;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  const std::string err = parse(argc, argv, o);
  if (!err.empty()) return usage_error(err);
  return run(o);
}
