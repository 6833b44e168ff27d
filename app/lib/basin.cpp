#include "panservo/app/basin.hpp"

#include <cstdio>

#include "panservo/app/sweep.hpp"
#include "panservo/core/nav.hpp"
#include "panservo/core/sensor.hpp"

namespace panservo {

namespace {

bool finite_range(double lo, double hi) {
  return std::isfinite(lo) && std::isfinite(hi) && lo < hi;
}

// The map of the points (step i, step j) of the grid of `axes` (its p1s, p2s, theta, alpha):
// `start_of` gives each point's start (-1: not a start), `runs` each start's run.
BasinMap map_of(const BasinMap& axes, int step, const std::vector<int>& start_of,
                const std::vector<RunMetrics>& runs) {
  const std::size_t nx = axes.p1s.size(), ny = axes.p2s.size(), s = static_cast<std::size_t>(step);
  BasinMap map;
  map.theta = axes.theta;
  map.alpha = axes.alpha;
  for (std::size_t i = 0; i < nx; i += s) map.p1s.push_back(axes.p1s[i]);
  for (std::size_t j = 0; j < ny; j += s) map.p2s.push_back(axes.p2s[j]);
  for (std::size_t j = 0; j < ny; j += s)
    for (std::size_t i = 0; i < nx; i += s) {
      const int start = start_of[j * nx + i];
      if (start < 0) {
        map.outcome.push_back(BasinOutcome::not_a_start);
        map.settling_time.push_back(NAN);
        map.final_error.push_back(NAN);
        map.landmark_lost.push_back(0);
        continue;
      }
      const RunMetrics& m = runs[static_cast<std::size_t>(start)];
      const BasinOutcome oc = basin_outcome(m);
      map.outcome.push_back(oc);
      ++map.counts[static_cast<int>(oc)];
      ++map.starts;
      map.settling_time.push_back(m.converged ? m.settling_time : NAN);
      map.final_error.push_back(m.final_error);
      map.landmark_lost.push_back(m.landmark_lost);
    }
  return map;
}

}  // namespace

const char* to_string(BasinOutcome o) {
  switch (o) {
    case BasinOutcome::converged:
      return "converged";
    case BasinOutcome::landmark_lost:
      return "landmark_lost";
    case BasinOutcome::not_settled:
      return "not_settled";
    case BasinOutcome::not_a_start:
      break;
  }
  return "not_a_start";
}

BasinOutcome basin_outcome(const RunMetrics& m) {
  return m.converged           ? BasinOutcome::converged
         : m.landmark_lost > 0 ? BasinOutcome::landmark_lost
                               : BasinOutcome::not_settled;
}

std::string BasinMap::csv() const {
  std::string out = "p1,p2,theta,alpha,outcome,settling_time,final_error,landmark_lost\n";
  const std::size_t nx = p1s.size();
  for (std::size_t k = 0; k < outcome.size(); ++k) {
    out += format_number(p1s[k % nx]) + "," + format_number(p2s[k / nx]) + "," +
           format_number(theta) + "," + format_number(alpha) + "," + to_string(outcome[k]) + "," +
           format_number(settling_time[k]) + "," + format_number(final_error[k]) + "," +
           std::to_string(landmark_lost[k]) + "\n";
  }
  return out;
}

std::vector<int> basin_levels(int nx, int ny) {
  // At least 5 points along each axis: a coarser level shows too little to be worth a map.
  std::vector<int> steps;
  for (int step = 2; step <= 1000 && (nx - 1) % step == 0 && (ny - 1) % step == 0 &&
                     (nx - 1) / step >= 4 && (ny - 1) / step >= 4;
       step *= 2)
    steps.insert(steps.begin(), step);
  return steps;
}

BasinMap compute_basin(const Scene& base, const BasinSpec& spec,
                       const std::function<void(std::uint64_t, std::uint64_t)>& progress,
                       const std::atomic<bool>* stop,
                       const std::function<void(const BasinMap&)>& level) {
  if (spec.nx < 2 || spec.ny < 2 || spec.nx > 1000 || spec.ny > 1000)
    throw SceneError("basin: the grid must have 2 to 1000 points along each axis, not " +
                     std::to_string(spec.nx) + "x" + std::to_string(spec.ny));
  const Vec3 g = base.nf.z_goal;
  const double x0 = std::isnan(spec.x0) ? g[0] - 2 : spec.x0;
  const double x1 = std::isnan(spec.x1) ? g[0] + 2 : spec.x1;
  const double y0 = std::isnan(spec.y0) ? g[1] - 3 : spec.y0;
  const double y1 = std::isnan(spec.y1) ? g[1] : spec.y1;
  if (!finite_range(x0, x1)) throw SceneError("basin: the p1 range must be finite with LO < HI");
  if (!finite_range(y0, y1)) throw SceneError("basin: the p2 range must be finite with LO < HI");
  BasinMap axes;
  axes.theta = spec.theta.value_or(base.initial.theta);
  axes.alpha = spec.alpha.value_or(base.initial.alpha);
  if (!std::isfinite(axes.theta) || std::abs(axes.theta) > 100 || !std::isfinite(axes.alpha) ||
      std::abs(axes.alpha) > 100)
    throw SceneError("basin: theta and alpha must be finite angles [rad], |angle| <= 100");
  if (!(spec.max_phi >= 0 && spec.max_phi <= 1))
    throw SceneError("basin: max_phi must be in [0, 1], not " + format_number(spec.max_phi));
  if (!(spec.tolerance >= 1e-6 && spec.tolerance <= 10))
    throw SceneError("basin: the tolerance must be in [1e-6, 10] m, not " +
                     format_number(spec.tolerance));

  const int nx = spec.nx, ny = spec.ny;
  // p1 of point i: x0 + (x1 - x0) i / (nx - 1), so that a coarse level's values are exactly
  // those of its own grid ((x1 - x0) 2i / (2n) rounds as (x1 - x0) i / n).
  for (int i = 0; i < nx; ++i) axes.p1s.push_back(x0 + (x1 - x0) * i / (nx - 1));
  for (int j = 0; j < ny; ++j) axes.p2s.push_back(y0 + (y1 - y0) * j / (ny - 1));
  // The grid's starts: at rest, in V, phi <= max_phi; the others are not starts. Start (and
  // run) s is the s-th start in row order, whatever order the runs are run in.
  SweepSpec sweep_spec;
  sweep_spec.tolerance = spec.tolerance;
  sweep_spec.jobs = spec.jobs;
  sweep_spec.stop_when_decided = spec.stop_when_decided;
  sweep_spec.cache = spec.cache;
  const auto points = static_cast<std::size_t>(nx * ny);
  std::vector<int> start_of(points, -1);
  for (std::size_t k = 0; k < points; ++k) {
    BodyState x;
    x.p1 = axes.p1s[k % static_cast<std::size_t>(nx)];
    x.p2 = axes.p2s[k / static_cast<std::size_t>(nx)];
    x.theta = axes.theta;
    x.alpha = axes.alpha;
    if (!in_visible_set(base.sensor, x.z()) ||
        phi_z_value(base.sensor, base.nf, x.z()) > spec.max_phi)
      continue;
    start_of[k] = static_cast<int>(sweep_spec.start_list.size());
    sweep_spec.start_list.push_back(x);
  }
  if (sweep_spec.start_list.empty())
    throw SceneError("basin: no point of the grid is in V with phi <= " +
                     format_number(spec.max_phi));
  const Sweep sweep(base, sweep_spec);

  // The order of the runs: each coarse level's new starts (coarsest first), then the rest.
  std::vector<int> steps = spec.coarse_first ? basin_levels(nx, ny) : std::vector<int>{};
  steps.push_back(1);
  std::vector<std::uint64_t> order;
  std::vector<std::size_t> level_end;
  std::vector<char> queued(points, 0);
  for (const int step : steps) {
    for (int j = 0; j < ny; j += step)
      for (int i = 0; i < nx; i += step) {
        const auto k = static_cast<std::size_t>(j * nx + i);
        if (start_of[k] < 0 || queued[k]) continue;
        queued[k] = 1;
        order.push_back(static_cast<std::uint64_t>(start_of[k]));
      }
    level_end.push_back(order.size());
  }

  std::vector<RunMetrics> runs(sweep_spec.start_list.size());
  std::uint64_t done = 0;
  std::size_t next_level = 0;
  if (progress) progress(0, runs.size());
  sweep.run_list(
      order,
      [&](const RunMetrics& m) {
        runs[static_cast<std::size_t>(m.start)] = m;
        ++done;
        if (progress) progress(done, runs.size());
        for (; next_level + 1 < steps.size() && level_end[next_level] <= done; ++next_level)
          if (level) level(map_of(axes, steps[next_level], start_of, runs));
      },
      stop);
  return map_of(axes, 1, start_of, runs);
}

// A refused spec throws: BackgroundJob's final result then carries the error (and no map).
void BasinJob::start(const Scene& base, const BasinSpec& spec) {
  run([base, spec](Context& c) {
    Result last;
    last.final = true;
    last.map = compute_basin(
        base, spec,
        [&](std::uint64_t done, std::uint64_t total) {
          c.total = total;
          c.done = done;
        },
        &c.stop,
        [&](const BasinMap& coarse) {
          Result r;
          r.map = coarse;
          c.post(std::move(r));
        });
    last.cancelled = c.done.load() < static_cast<std::uint64_t>(last.map.starts);
    c.post(std::move(last));
  });
}

}  // namespace panservo
