// panservo basin: for fixed gains, starts at rest over a grid of the task plane (one heading
// and pan angle) run to the end, each coloured by outcome and settling time (docs/sweeps.md,
// "Basin maps").
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "command.hpp"
#include "files.hpp"
#include "panservo/app/basin.hpp"
#include "progress.hpp"
#include "scene_options.hpp"
#ifdef PANSERVO_WITH_RENDER
#include "sweep_figures.hpp"
#endif

namespace panservo {

namespace {

struct BasinOptions {
  SceneOptions scene;
  std::string grid = "41x31", x, y, out;
  std::optional<double> theta, alpha;  // none: the scene's
  double max_phi = 1.0, tolerance = 0.05;
  int jobs = 0;
  bool full_runs = false;
};

// "LO:HI" into lo, hi (lo < hi, finite); false when it is not that.
bool parse_range(const std::string& s, double& lo, double& hi) {
  char tail = 0;
  return std::sscanf(s.c_str(), "%lf:%lf%c", &lo, &hi, &tail) == 2 && std::isfinite(lo) &&
         std::isfinite(hi) && lo < hi;
}

int run_basin(const BasinOptions& o) {
  namespace fs = std::filesystem;
  const Scene base = o.scene.load();
  BasinSpec spec;
  const auto x = o.grid.find('x');
  if (x == std::string::npos ||
      !parse_whole(std::string_view(o.grid).substr(0, x), 2, 1000, spec.nx) ||
      !parse_whole(std::string_view(o.grid).substr(x + 1), 2, 1000, spec.ny))
    throw SceneError("--grid " + o.grid + ": give NXxNY, each from 2 to 1000, e.g. 41x31");
  if (!o.x.empty() && !parse_range(o.x, spec.x0, spec.x1))
    throw SceneError("--x " + o.x + ": give LO:HI with LO < HI [m]");
  if (!o.y.empty() && !parse_range(o.y, spec.y0, spec.y1))
    throw SceneError("--y " + o.y + ": give LO:HI with LO < HI [m]");
  spec.theta = o.theta;
  spec.alpha = o.alpha;
  spec.max_phi = o.max_phi;
  spec.tolerance = o.tolerance;
  spec.stop_when_decided = !o.full_runs;
  spec.jobs =
      o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (o.out.empty()) throw SceneError("basin: --out DIR is required");

  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) throw std::runtime_error(o.out + ": cannot make the folder: " + ec.message());
  std::unique_ptr<Progress> progress;
  const auto t0 = std::chrono::steady_clock::now();
  const auto since_t0 = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  std::string levels;  // "; the 13x10 map after 0.6 s"
  const BasinMap map = compute_basin(
      base, spec,
      [&](std::uint64_t done, std::uint64_t total) {
        if (!progress) progress = std::make_unique<Progress>(total, "runs");
        progress->update(done);
      },
      nullptr,
      [&](const BasinMap& coarse) {
        char b[80];
        std::snprintf(b, sizeof b, "; the %zux%zu map after %.2f s", coarse.p1s.size(),
                      coarse.p2s.size(), since_t0());
        levels += b;
      });
  progress.reset();

  const std::string csv_path = (fs::path(o.out) / "basin.csv").string();
  write_text_file(csv_path, map.csv());
  std::printf(
      "basin: %d starts of %zu: %d converged, %d lost the landmark, %d not settled (%.2f s%s); "
      "%s\n",
      map.starts, map.outcome.size(), map.counts[0], map.counts[1], map.counts[2], since_t0(),
      levels.c_str(), csv_path.c_str());
#ifdef PANSERVO_WITH_RENDER
  const std::string png = (fs::path(o.out) / "basin.png").string();
  try {
    std::vector<double> outcome(map.outcome.size());
    for (std::size_t k = 0; k < outcome.size(); ++k) outcome[k] = static_cast<int>(map.outcome[k]);
    char title[96];
    std::snprintf(title, sizeof title, "theta = %.3g, alpha = %.3g rad", map.theta, map.alpha);
    write_basin(png, map.p1s, map.p2s, outcome, map.settling_time, title);
    std::printf("basin: %s\n", png.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "basin: the map was not drawn: %s (basin.csv is complete)\n", e.what());
    return kExitRuntime;
  }
#endif
  return kExitOk;
}

const Subcommand basin_command(
    "basin",
    "Basin map: starts at rest over a grid of the task plane (one heading and pan angle), "
    "coloured by outcome and settling time; basin.csv and basin.png",
    [](CLI::App& sub) {
      auto o = std::make_shared<BasinOptions>();
      o->scene.add_to(sub);
      sub.add_option("--grid", o->grid, "Points along p1 and p2")
          ->type_name("NXxNY")
          ->capture_default_str();
      sub.add_option("--x", o->x, "The p1 range [m] (default: the goal's p1 +- 2)")
          ->type_name("LO:HI");
      sub.add_option("--y", o->y, "The p2 range [m] (default: 3 m behind the goal to the goal)")
          ->type_name("LO:HI");
      sub.add_option("--theta", o->theta, "Heading of every start [rad] (default: the scene's)")
          ->check(finite_in(-100, 100));
      sub.add_option("--alpha", o->alpha, "Pan angle of every start [rad] (default: the scene's)")
          ->check(finite_in(-100, 100));
      sub.add_option("--max-phi", o->max_phi, "Points with phi above this are not starts")
          ->check(CLI::Range(0.0, 1.0))
          ->capture_default_str();
      sub.add_option("--tolerance", o->tolerance,
                     "Converged: the camera within this of the goal [m]")
          ->check(CLI::Range(1e-6, 10.0))
          ->capture_default_str();
      sub.add_option("--jobs", o->jobs, "Threads (default: every core)")
          ->check(CLI::Range(0, 1024));
      sub.add_flag("--full-runs", o->full_runs,
                   "Run every start to the end or until settled (default: a run stops once its "
                   "outcome is decided, at its first landmark loss)");
      sub.add_option("--out", o->out, "Folder for basin.csv and basin.png")->required();
      return [o] { return run_basin(*o); };
    });

}  // namespace

}  // namespace panservo
