// panservo sim: run a scene with no display, write the trace, print a summary.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "command.hpp"
#include "panservo/app/session.hpp"
#include "panservo/core/capabilities.hpp"
#include "panservo/scene/trace.hpp"
#include "scene_options.hpp"
#include "stop_signal.hpp"

namespace panservo {

namespace {

// eta counts as non-increasing when no tick raises it by more than this (rounding).
constexpr double kEtaTolerance = 1e-9;

int run_sim(const SceneOptions& opts, const std::string& trace_path, const std::string& robot) {
  const Scene scene = opts.load();
  Session session(scene, robot);
  // A robot on a port that is missing or not a terminal is a mistake in the command, as in
  // panservo link: refused, rather than sim.duration of wall time with the link down.
  if (LiveLink* link = session.backend().live_link(); link && !link->stats().port_open)
    throw std::invalid_argument(link->stats().error);
  session.check_bounds(!trace_path.empty());
  std::unique_ptr<CsvTraceWriter> csv;
  if (!trace_path.empty()) {
    csv = std::make_unique<CsvTraceWriter>(trace_path, session.backend());
    session.runner().add_sink(csv.get());
  }
  const auto t0 = std::chrono::steady_clock::now();
  // Ctrl-C or SIGTERM: the tick in hand is finished and the trace ends with a whole row.
  StopSignal::install();
  Runner& run = session.runner();
  for (std::int64_t i = run.stats().ticks; i < session.total_ticks() && !StopSignal::requested();
       ++i)
    run.step();
  run.finish();
  if (csv) csv->flush();  // the trace whole before a recording's failure is reported
  session.backend().finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (csv) csv->flush();

  const Runner& r = session.runner();
  const RunStats& st = r.stats();
  const GoalError err = goal_error(scene, r.last().x);
  std::printf(
      "sim %s: %.2f s simulated | camera error %.4f m, %.4f rad | max phi %.4f | eta "
      "non-increasing: %s (largest step %+.2e) | landmark lost %d | wall %.3f s (%.0fx real "
      "time)\n",
      session.backend().name(), r.time(), err.position, err.alpha, st.max_phi,
      st.max_eta_increase <= kEtaTolerance ? "yes" : "no", st.max_eta_increase, st.landmark_lost,
      wall, wall > 0 ? r.time() / wall : 0.0);
  if (StopSignal::requested()) {
    std::fprintf(stderr, "sim: interrupted at t = %.3f s%s%s\n", r.time(),
                 csv ? "; the trace is complete up to there: " : "", trace_path.c_str());
    return StopSignal::exit_status();
  }
  return kExitOk;
}

const Subcommand sim_command(
    "sim", "Run a scene with no display; write the trace as CSV; print a one-line summary",
    [](CLI::App& sub) {
      auto opts = std::make_shared<SceneOptions>();
      auto trace = std::make_shared<std::string>();
      auto robot = std::make_shared<std::string>();
      opts->add_to(sub);
      sub.add_option("--trace", *trace, "Write the trace to this CSV file (docs/trace.md)")
          ->type_name("OUT.csv");
      sub.add_option("--robot", *robot,
                     "Robot back-end instead of the scene's sim.plant, e.g. ideal")
          ->type_name("NAME[:ARG]");
      return [=] { return run_sim(*opts, *trace, *robot); };
    });

}  // namespace

}  // namespace panservo
