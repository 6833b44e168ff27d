// Basin maps (docs/sweeps.md, "Basin maps"): for fixed gains, starts at rest over a grid of the
// task plane at one heading and pan angle, each run to the end and classified by its outcome.
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "panservo/app/background_job.hpp"
#include "panservo/app/sweep.hpp"
#include "panservo/scene/scene.hpp"

namespace panservo {

struct BasinSpec {
  int nx = 41, ny = 31;  // points along p1 and p2, each 2 to 1000
  // The ranges [m]; NaN: the goal's p1 +- 2, and from 3 m behind the goal to the goal.
  double x0 = NAN, x1 = NAN, y0 = NAN, y1 = NAN;
  // Of every start [rad]; none: the scene's initial ones (a NaN is refused).
  std::optional<double> theta, alpha;
  double max_phi = 1.0;     // points with phi above this are not starts
  double tolerance = 0.05;  // converged: the camera within this of the goal [m]
  int jobs = 1;
  // Each run stops once its outcome is decided (SweepSpec::stop_when_decided): the outcomes
  // are the full runs' (Basin.EarlyStoppedOutcomesAreTheFullRuns'); a lost run's final_error
  // and landmark_lost are then those at its first loss. false: every run to the end.
  bool stop_when_decided = true;
  RunCache* cache = nullptr;  // runs to reuse (SweepSpec::cache); null: none
  // The coarse levels' points first (basin_levels), each level's map handed out as soon as
  // its runs are done; false: the points in row order. Either way the same runs (a run is
  // numbered by its point), so the same map.
  bool coarse_first = true;
};

enum class BasinOutcome : std::int8_t { not_a_start = -1, converged, landmark_lost, not_settled };
const char* to_string(BasinOutcome o);
// A run's outcome: converged, else landmark lost (at least once), else not settled.
BasinOutcome basin_outcome(const RunMetrics& m);

struct BasinMap {
  std::vector<double> p1s, p2s;  // the grid's axes
  double theta = 0, alpha = 0;
  // Per point, row-major with p1 fastest (index j * nx + i).
  std::vector<BasinOutcome> outcome;
  std::vector<double> settling_time;  // NaN unless converged
  std::vector<double> final_error;    // NaN when not a start
  std::vector<int> landmark_lost;
  int starts = 0;
  int counts[3] = {0, 0, 0};  // converged, landmark lost, not settled

  // basin.csv: one row per point (docs/sweeps.md).
  std::string csv() const;
};

// The coarse grids whose points are among an nx x ny grid's, coarsest first, as steps: level
// `step` is every step-th point along both axes, a ((nx - 1) / step + 1) x ((ny - 1) / step + 1)
// grid, for step = 2, 4, ... while it divides nx - 1 and ny - 1 (25x19: 13x10; 41x31: 21x16;
// 81x61: 21x16, 41x31; 13x10: none).
std::vector<int> basin_levels(int nx, int ny);

// Checks the spec (throws SceneError naming what is wrong), then runs every start on spec.jobs
// threads. `progress` gets the number of runs done, from one thread at a time. With
// spec.coarse_first, `level` gets each coarse level's map (basin_levels, coarsest first) once
// its runs are done, from one thread at a time: the map of that coarser grid, point for point
// the whole map's there (and the coarse grid's own map when the seed does not change a run, as
// on the ideal plant without noise). When `stop` is set, the runs not begun are not run and
// the result is incomplete (its outcomes are not to be shown).
BasinMap compute_basin(
    const Scene& base, const BasinSpec& spec,
    const std::function<void(std::uint64_t done, std::uint64_t total)>& progress = {},
    const std::atomic<bool>* stop = nullptr,
    const std::function<void(const BasinMap& coarse)>& level = {});

struct BasinJobResult {
  BasinMap map;        // a coarse level's, or (final) the whole grid's
  bool final = false;  // the last result of the job: the whole map, or cancelled, or failed
  bool cancelled = false;
  std::string error;   // why there is no map (the spec's refusal); empty: none
  double seconds = 0;  // from start() to this result (wall time)
};

// A basin map computed on a thread of its own (the GUI's overlay), its coarse levels handed out
// first (done() and total() count its runs).
class BasinJob : public BackgroundJob<BasinJobResult> {
 public:
  using Result = BasinJobResult;
  // Starts a map of `base` (cancelling and joining the one running); spec.cache, when given,
  // must outlive the job.
  void start(const Scene& base, const BasinSpec& spec);
};

}  // namespace panservo
