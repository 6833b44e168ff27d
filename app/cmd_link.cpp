// panservo link: the host side of the serial link with no display (docs/link.md). Runs the
// controller on the robot's measurements in wall-clock time and writes the trace as it goes
// (the columns of `panservo sim` plus the link statistics).
#include <atomic>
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
#include "panservo/app/session.hpp"
#include "panservo/core/capabilities.hpp"
#include "panservo/core/params.hpp"
#include "panservo/scene/trace.hpp"
#include "scene_options.hpp"
#include "stop_signal.hpp"

namespace panservo {

namespace {

// The trace is flushed this often at least (wall time), so a crash loses at most this much
// (plus one drain period of the writer thread).
constexpr int kFlushMs = 50;
constexpr auto kDrainPeriod = std::chrono::milliseconds(10);

// Writes the trace on a thread of its own, so that formatting rows and flushing them to the
// file never sit between a measurement's arrival and its command (docs/performance.md). The
// runner thread only copies each sample into a ring (single producer, single consumer, no lock,
// no allocation, no wake-up); the writer drains it every 10 ms. When the writer falls a whole
// ring behind, new samples are dropped and counted rather than waited for.
class BackgroundTrace final : public SampleSink {
 public:
  BackgroundTrace(const std::string& path, const RobotBackend& backend)
      : csv_(path, backend, kFlushMs), ring_(kRing), writer_([this] { run(); }) {}
  ~BackgroundTrace() { stop(); }
  BackgroundTrace(const BackgroundTrace&) = delete;
  BackgroundTrace& operator=(const BackgroundTrace&) = delete;

  void on_sample(const Sample& s) override {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= kRing) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    ring_[head % kRing] = s;
    head_.store(head + 1, std::memory_order_release);
  }

  // Stops the writer after it wrote every sample; then flushes (throws on a write error).
  void finish() {
    stop();
    csv_.flush();
  }
  std::uint64_t dropped() const { return dropped_.load(); }

 private:
  static constexpr std::size_t kRing = 2048;  // 4 s of rows at 500 Hz

  void drain() {
    const std::size_t head = head_.load(std::memory_order_acquire);
    std::size_t tail = tail_.load(std::memory_order_relaxed);
    for (; tail != head; ++tail) {
      csv_.on_sample(ring_[tail % kRing]);
      tail_.store(tail + 1, std::memory_order_release);
    }
  }
  void run() {
    while (!stop_.load()) {
      std::this_thread::sleep_for(kDrainPeriod);
      drain();
    }
    drain();
  }
  void stop() {
    if (!writer_.joinable()) return;
    stop_ = true;
    writer_.join();
  }

  CsvTraceWriter csv_;
  std::vector<Sample> ring_;
  std::atomic<std::size_t> head_{0}, tail_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<bool> stop_{false};
  std::thread writer_;
};

struct ParamChange {
  double at = 0;
  const Param<SceneConfig>* param = nullptr;  // a PARAMS entry of the parameter table
  double value = 0;
};

// "controller.k1" or its short form "k1": an entry PARAMS carries (table flag kWire).
const Param<SceneConfig>* wire_param(std::string_view key) {
  for (const Param<SceneConfig>* p : wire_params())
    if (p->info.key == key || p->info.name() == key) return p;
  return nullptr;
}

std::string wire_names() {
  std::string out;
  for (const Param<SceneConfig>* p : wire_params())
    out += (out.empty() ? "" : ", ") + std::string(p->info.name());
  return out;
}

ParamChange parse_param_at(const std::string& s) {
  // T:KEY=VALUE
  const auto colon = s.find(':'), eq = s.find('=');
  const auto refuse = [&](const std::string& why) {
    throw CLI::ValidationError("--param-at", "'" + s + "': " + why);
  };
  if (colon == std::string::npos || eq == std::string::npos || eq < colon)
    refuse("expected T:KEY=VALUE, e.g. 2.5:k1=3");
  ParamChange p;
  std::size_t used = 0;
  try {
    p.at = std::stod(s.substr(0, colon), &used);
  } catch (const std::exception&) {
    used = std::string::npos;
  }
  if (used != colon || !std::isfinite(p.at) || p.at < 0) refuse("T must be a time >= 0 [s]");
  const std::string key = s.substr(colon + 1, eq - colon - 1), v = s.substr(eq + 1);
  p.param = wire_param(key);
  if (!p.param) refuse("unknown gain '" + key + "' (" + wire_names() + ")");
  const ParamInfo& info = p.param->info;
  if (info.type == ParamType::choice) {
    p.value = info.choice_index(v);
  } else {
    try {
      p.value = std::stod(v, &used);
    } catch (const std::exception&) {
      used = std::string::npos;
    }
    if (used != v.size()) refuse("expected a number after '='");
  }
  if (const std::string why = info.check(p.value); !why.empty())
    refuse(std::string(info.key) + " " + why);
  return p;
}

int run_link(const SceneOptions& so, const std::string& robot, double duration,
             const std::string& trace_path, const std::vector<ParamChange>& changes) {
  if (robot.rfind("serial:", 0) != 0)
    throw std::invalid_argument(
        "--robot " + robot +
        ": link drives a robot over a serial line: --robot serial:PATH[@BAUD]");
  Scene scene = so.load();
  scene.sim.duration = duration;
  Session session(scene, robot);
  LiveLink* link = session.backend().live_link();
  if (!link) throw std::invalid_argument("--robot " + robot + " is not a live link");
  // A port missing (or not a terminal) at the start is a mistake in the command (exit 2); later
  // it is an unplugged cable.
  if (!link->stats().port_open) throw std::invalid_argument(link->stats().error);
  std::unique_ptr<BackgroundTrace> bg;
  if (!trace_path.empty()) {
    bg = std::make_unique<BackgroundTrace>(trace_path, session.backend());
    session.runner().add_sink(bg.get());
  }
  StopSignal::install();
  std::signal(SIGPIPE, SIG_IGN);

  auto print_log = [&] {
    for (const std::string& line : link->take_log()) std::printf("link: %s\n", line.c_str());
    std::fflush(stdout);
  };
  Runner& r = session.runner();
  r.reset(scene.initial);
  std::vector<bool> done(changes.size(), false);
  while (!StopSignal::requested() && r.time() < duration) {
    r.step();
    for (std::size_t i = 0; i < changes.size(); ++i) {
      if (done[i] || r.time() < changes[i].at) continue;
      done[i] = true;
      ControllerConfig c = session.controller().config();
      SceneConfig sc;
      sc.controller = c;
      changes[i].param->set(sc, changes[i].value);
      c = sc.controller;
      // The host's own controller takes the gains at once (it drives in host mode and
      // monitors in onboard mode); PARAMS gives them to the robot.
      session.controller().set_config(c);
      link->push_params(c);
      std::printf("link: t=%.3f PARAMS %s=%g sent\n", r.time(),
                  std::string(changes[i].param->info.key).c_str(), changes[i].value);
    }
    print_log();
  }
  r.finish();
  link->send_brake();
  print_log();
  if (bg) bg->finish();

  link->settle_stats();
  const LinkStats st = link->stats();
  const GoalError err = goal_error(scene, r.last().x);
  std::printf(
      "link %s: %.2f s | %s in control | link lost %d | %.0f measurements/s, %.0f commands/s | "
      "rtt %.2f ms | command latency p99 %.0f us | crc errors %llu, dropped seq %llu, reordered "
      "%llu, duplicates %llu | link faults %d | params acked %d | camera error %.4f m, %.4f rad "
      "(estimated)\n",
      robot.c_str(), r.time(), to_string(st.side), st.link_lost, st.meas_rate_hz, st.cmd_rate_hz,
      st.rtt_ms, st.cmd_latency_p99_us, static_cast<unsigned long long>(st.crc_errors),
      static_cast<unsigned long long>(st.dropped_seq),
      static_cast<unsigned long long>(st.reordered), static_cast<unsigned long long>(st.duplicates),
      st.link_faults, st.params_acked, err.position, err.alpha);
  // The whole run's figures (docs/performance.md, "Serial link").
  std::printf(
      "link latency: %llu commands | measurement arrival -> command written: p50 %.0f us, p99 "
      "%.0f us, max %.0f us | measurements superseded %llu | trace rows dropped %llu\n",
      static_cast<unsigned long long>(st.cmd_timed), st.cmd_latency_p50_all_us,
      st.cmd_latency_p99_all_us, st.cmd_latency_max_us,
      static_cast<unsigned long long>(st.meas_superseded),
      static_cast<unsigned long long>(bg ? bg->dropped() : 0));
  // README.md's statuses, as for sim and render: a signal is 128 + its number; a link that
  // never came up or a port that failed and stayed closed is a runtime failure.
  if (StopSignal::requested()) {
    std::fprintf(stderr, "panservo link: interrupted at t = %.3f s\n", r.time());
    return StopSignal::exit_status();
  }
  if (!st.port_open) {
    std::fprintf(stderr, "panservo link: the port failed during the run and did not reopen: %s\n",
                 st.error.c_str());
    return kExitRuntime;
  }
  if (!st.link_up && st.link_lost == 0) {
    std::fprintf(stderr,
                 "panservo link: the link never came up in %.2f s: no HELLO and measurements "
                 "from the robot (%llu intact frames, %llu bytes received)\n",
                 r.time(), static_cast<unsigned long long>(st.frames_rx),
                 static_cast<unsigned long long>(st.bytes_rx));
    return kExitRuntime;
  }
  // Commands that were sent but not applied are a failure of the run (docs/link.md, "Link
  // faults"), whatever the rest says.
  if (st.link_faults > 0) {
    std::fprintf(stderr,
                 "panservo link: LINK FAULT: %d time(s) the robot applied none of the commands "
                 "sent (its watchdog braked); rtt %.0f ms\n",
                 st.link_faults, st.rtt_ms);
    return kExitRuntime;
  }
  return kExitOk;
}

const Subcommand link_command(
    "link",
    "Drive a robot over a serial line with no display; write the trace with link statistics",
    [](CLI::App& sub) {
      auto so = std::make_shared<SceneOptions>();
      auto robot = std::make_shared<std::string>();
      auto trace = std::make_shared<std::string>();
      auto duration = std::make_shared<double>(0);
      auto params = std::make_shared<std::vector<std::string>>();
      so->add_to(sub);
      sub.add_option("--robot", *robot,
                     "The robot: serial:PATH[@BAUD], e.g. serial:/dev/ttyUSB0@115200")
          ->required()
          ->type_name("serial:PATH[@BAUD]");
      sub.add_option("--duration", *duration, "Run this many seconds of wall time")
          ->required()
          ->check(finite_in(0, 1e6, true));
      sub.add_option("--trace", *trace,
                     "Write the trace to this CSV file as the run goes (flushed every 50 ms)")
          ->type_name("OUT.csv");
      sub.add_option("--param-at", *params,
                     "At time T change a gain and send PARAMS to the robot, e.g. 2.5:k1=3")
          ->type_name("T:KEY=VALUE")
          ->check([](const std::string& s) {
            try {
              parse_param_at(s);
            } catch (const CLI::ValidationError& e) {
              return std::string(e.what());
            }
            return std::string();
          });
      return [=] {
        std::vector<ParamChange> changes;
        for (const std::string& s : *params) changes.push_back(parse_param_at(s));
        return run_link(*so, *robot, *duration, *trace, changes);
      };
    });

}  // namespace

}  // namespace panservo
