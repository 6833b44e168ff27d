// panservo basin: for fixed gains, starts at rest over a grid of the task plane (one heading
// and pan angle) run to the end, each coloured by outcome and settling time (docs/sweeps.md,
// "Basin maps").
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "command.hpp"
#include "files.hpp"
#include "panservo/app/sweep.hpp"
#include "panservo/core/nav.hpp"
#include "panservo/core/sensor.hpp"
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
  double theta = NAN, alpha = NAN, max_phi = 1.0, tolerance = 0.05;
  int jobs = 0;
};

// "LO:HI" into lo, hi (lo < hi, finite); false when it is not that.
bool parse_range(const std::string& s, double& lo, double& hi) {
  char tail = 0;
  return std::sscanf(s.c_str(), "%lf:%lf%c", &lo, &hi, &tail) == 2 && std::isfinite(lo) &&
         std::isfinite(hi) && lo < hi;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

int run_basin(const BasinOptions& o) {
  namespace fs = std::filesystem;
  const Scene base = o.scene.load();
  int nx = 0, ny = 0;
  char tail = 0;
  if (std::sscanf(o.grid.c_str(), "%dx%d%c", &nx, &ny, &tail) != 2 || nx < 2 || ny < 2 ||
      nx > 1000 || ny > 1000)
    throw SceneError("--grid " + o.grid + ": give NXxNY, each from 2 to 1000, e.g. 41x31");
  const Vec3 g = base.nf.z_goal;
  double x0 = g[0] - 2, x1 = g[0] + 2, y0 = g[1] - 3, y1 = g[1];
  if (!o.x.empty() && !parse_range(o.x, x0, x1))
    throw SceneError("--x " + o.x + ": give LO:HI with LO < HI [m]");
  if (!o.y.empty() && !parse_range(o.y, y0, y1))
    throw SceneError("--y " + o.y + ": give LO:HI with LO < HI [m]");
  const double theta = std::isnan(o.theta) ? base.initial.theta : o.theta;
  const double alpha = std::isnan(o.alpha) ? base.initial.alpha : o.alpha;
  if (!std::isfinite(theta) || std::abs(theta) > 100 || !std::isfinite(alpha) ||
      std::abs(alpha) > 100)
    throw SceneError("--theta and --alpha must be finite angles [rad], |angle| <= 100");
  if (o.out.empty()) throw SceneError("basin: --out DIR is required");

  // The grid's starts: at rest, in V, phi <= --max-phi; the others are not starts.
  std::vector<double> p1s, p2s;
  for (int i = 0; i < nx; ++i) p1s.push_back(x0 + (x1 - x0) * i / (nx - 1));
  for (int j = 0; j < ny; ++j) p2s.push_back(y0 + (y1 - y0) * j / (ny - 1));
  SweepSpec spec;
  spec.tolerance = o.tolerance;
  spec.jobs =
      o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<int> start_of(static_cast<std::size_t>(nx * ny), -1);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      BodyState x;
      x.p1 = p1s[static_cast<std::size_t>(i)];
      x.p2 = p2s[static_cast<std::size_t>(j)];
      x.theta = theta;
      x.alpha = alpha;
      if (!in_visible_set(base.sensor, x.z()) ||
          phi_z_value(base.sensor, base.nf, x.z()) > o.max_phi)
        continue;
      start_of[static_cast<std::size_t>(j * nx + i)] = static_cast<int>(spec.start_list.size());
      spec.start_list.push_back(x);
    }
  if (spec.start_list.empty())
    throw SceneError("basin: no point of the grid is in V with phi <= " + num(o.max_phi));
  const Sweep sweep(base, spec);

  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) throw std::runtime_error(o.out + ": cannot make the folder: " + ec.message());
  std::vector<RunMetrics> runs(spec.start_list.size());
  Progress progress(runs.size(), "runs");
  std::uint64_t done = 0;
  sweep.run_all([&](const RunMetrics& m) {
    runs[static_cast<std::size_t>(m.start)] = m;
    progress.update(++done);
  });

  std::vector<double> outcome(start_of.size(), -1), settling(start_of.size(), NAN);
  int count[3] = {0, 0, 0};
  std::string csv = "p1,p2,theta,alpha,outcome,settling_time,final_error,landmark_lost\n";
  static const char* kOutcome[] = {"converged", "landmark_lost", "not_settled"};
  for (std::size_t k = 0; k < start_of.size(); ++k) {
    const double p1 = p1s[k % static_cast<std::size_t>(nx)];
    const double p2 = p2s[k / static_cast<std::size_t>(nx)];
    csv += num(p1) + "," + num(p2) + "," + num(theta) + "," + num(alpha) + ",";
    if (start_of[k] < 0) {
      csv += "not_a_start,nan,nan,0\n";
      continue;
    }
    const RunMetrics& m = runs[static_cast<std::size_t>(start_of[k])];
    const int oc = m.converged ? 0 : m.landmark_lost > 0 ? 1 : 2;
    outcome[k] = oc;
    ++count[oc];
    if (m.converged) settling[k] = m.settling_time;
    csv += std::string(kOutcome[oc]) + "," + num(m.converged ? m.settling_time : NAN) + "," +
           num(m.final_error) + "," + std::to_string(m.landmark_lost) + "\n";
  }
  const std::string csv_path = (fs::path(o.out) / "basin.csv").string();
  write_text_file(csv_path, csv);
  std::printf("basin: %zu starts of %d: %d converged, %d lost the landmark, %d not settled; %s\n",
              spec.start_list.size(), nx * ny, count[0], count[1], count[2], csv_path.c_str());
#ifdef PANSERVO_WITH_RENDER
  const std::string png = (fs::path(o.out) / "basin.png").string();
  try {
    char title[96];
    std::snprintf(title, sizeof title, "theta = %.3g, alpha = %.3g rad", theta, alpha);
    write_basin(png, p1s, p2s, outcome, settling, title);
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
      sub.add_option("--theta", o->theta, "Heading of every start [rad] (default: the scene's)");
      sub.add_option("--alpha", o->alpha, "Pan angle of every start [rad] (default: the scene's)");
      sub.add_option("--max-phi", o->max_phi, "Points with phi above this are not starts")
          ->check(CLI::Range(0.0, 1.0))
          ->capture_default_str();
      sub.add_option("--tolerance", o->tolerance,
                     "Converged: the camera within this of the goal [m]")
          ->check(CLI::Range(1e-6, 10.0))
          ->capture_default_str();
      sub.add_option("--jobs", o->jobs, "Threads (default: every core)")
          ->check(CLI::Range(0, 1024));
      sub.add_option("--out", o->out, "Folder for basin.csv and basin.png")->required();
      return [o] { return run_basin(*o); };
    });

}  // namespace

}  // namespace panservo
