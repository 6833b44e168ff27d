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

BasinMap compute_basin(const Scene& base, const BasinSpec& spec,
                       const std::function<void(std::uint64_t, std::uint64_t)>& progress,
                       const std::atomic<bool>* stop) {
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
  BasinMap map;
  map.theta = spec.theta.value_or(base.initial.theta);
  map.alpha = spec.alpha.value_or(base.initial.alpha);
  if (!std::isfinite(map.theta) || std::abs(map.theta) > 100 || !std::isfinite(map.alpha) ||
      std::abs(map.alpha) > 100)
    throw SceneError("basin: theta and alpha must be finite angles [rad], |angle| <= 100");
  if (!(spec.max_phi >= 0 && spec.max_phi <= 1))
    throw SceneError("basin: max_phi must be in [0, 1], not " + format_number(spec.max_phi));
  if (!(spec.tolerance >= 1e-6 && spec.tolerance <= 10))
    throw SceneError("basin: the tolerance must be in [1e-6, 10] m, not " +
                     format_number(spec.tolerance));

  const int nx = spec.nx, ny = spec.ny;
  for (int i = 0; i < nx; ++i) map.p1s.push_back(x0 + (x1 - x0) * i / (nx - 1));
  for (int j = 0; j < ny; ++j) map.p2s.push_back(y0 + (y1 - y0) * j / (ny - 1));
  // The grid's starts: at rest, in V, phi <= max_phi; the others are not starts.
  SweepSpec sweep_spec;
  sweep_spec.tolerance = spec.tolerance;
  sweep_spec.jobs = spec.jobs;
  sweep_spec.stop_when_decided = spec.stop_when_decided;
  sweep_spec.cache = spec.cache;
  const auto points = static_cast<std::size_t>(nx * ny);
  std::vector<int> start_of(points, -1);
  for (std::size_t k = 0; k < points; ++k) {
    BodyState x;
    x.p1 = map.p1s[k % static_cast<std::size_t>(nx)];
    x.p2 = map.p2s[k / static_cast<std::size_t>(nx)];
    x.theta = map.theta;
    x.alpha = map.alpha;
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

  std::vector<RunMetrics> runs(sweep_spec.start_list.size());
  std::uint64_t done = 0;
  sweep.run_all(
      [&](const RunMetrics& m) {
        runs[static_cast<std::size_t>(m.start)] = m;
        if (progress) progress(++done, runs.size());
      },
      stop);

  map.starts = static_cast<int>(runs.size());
  map.outcome.assign(points, BasinOutcome::not_a_start);
  map.settling_time.assign(points, NAN);
  map.final_error.assign(points, NAN);
  map.landmark_lost.assign(points, 0);
  for (std::size_t k = 0; k < points; ++k) {
    if (start_of[k] < 0) continue;
    const RunMetrics& m = runs[static_cast<std::size_t>(start_of[k])];
    const BasinOutcome oc = basin_outcome(m);
    map.outcome[k] = oc;
    ++map.counts[static_cast<int>(oc)];
    if (m.converged) map.settling_time[k] = m.settling_time;
    map.final_error[k] = m.final_error;
    map.landmark_lost[k] = m.landmark_lost;
  }
  return map;
}

}  // namespace panservo
