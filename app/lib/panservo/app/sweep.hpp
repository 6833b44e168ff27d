// Sweeps (docs/sweeps.md): runs of a base scene over a grid of parameter values, starts and
// seeds, each reduced to metrics. A run is a pure function of (base scene, cell, start, seed),
// numbered in one fixed order, so its row is the same bytes whatever thread or shard ran it.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "panservo/scene/grid.hpp"
#include "panservo/scene/scene.hpp"

namespace panservo {

// SplitMix64: the 64-bit mix seeds are derived with (sweeps, certify).
std::uint64_t mix(std::uint64_t x);
// A number as the studies' CSV files write it: %.10g, "nan" for NaN (runs.csv, basin.csv,
// certify's tables).
std::string format_number(double v);

// The most threads a sweep or basin map may ask for.
inline constexpr int kMaxJobs = 1024;

struct SweepSpec {
  std::vector<GridAxis> axes;
  int starts = 0;           // random starts per cell; 0: the scene's own start
  int seeds = 1;            // disturbance and noise seeds per start
  std::uint64_t seed = 0;   // everything random follows from it
  double max_phi = 0.9;     // starts with phi above this are drawn again
  double tolerance = 0.05;  // converged: camera within this of the goal [m] (and 0.05 rad)
  double hold = 2.0;        // settled: within tolerance and at rest for this long [s]
  int jobs = 1;
  int shard = 0, shards = 1;          // this process runs the runs r with r % shards == shard
  std::vector<BodyState> start_list;  // given starts instead of random ones (a basin map)
  // A basin map's runs: each stops as soon as its outcome is decided (basin_outcome): at its
  // first landmark loss (it can no longer converge) as well as once settled. Its metrics are
  // then those of the run up to there (final_error, landmark_lost = 1, t_end, ...).
  bool stop_when_decided = false;
  // Runs of earlier sweeps to reuse (not owned; null: none): a run whose scene (start and seed
  // included) and settings were run before is not run again (the GUI's basin overlay).
  class RunCache* cache = nullptr;
};

// Everything one run gives (docs/sweeps.md, "Metrics").
struct RunMetrics {
  std::uint64_t run = 0, cell = 0;
  int start = 0, seed_index = 0;
  std::uint64_t seed = 0;
  BodyState x0;
  bool converged = false;
  double settling_time = 0;  // NaN when never settled
  double final_error = 0;    // camera position error at the end [m]
  double final_alpha_error = 0;
  double max_phi = 0, max_eta_rise = 0;
  int landmark_lost = 0;
  double saturated_share = 0;             // share of ticks with a command beyond a limit
  std::vector<double> saturated_by_kind;  // the same per saturation kind of the back-end
  double effort = 0;                      // integral of v1^2 + v3^2 + u2^2 dt
  double min_margin = 0;   // smallest distance of y to the image boundary over the run
  double t_end = 0;        // simulated time when the run stopped
  bool seeded = false;     // the seed changes this run (RobotBackend::seeded)
  double sheet_moved = 0;  // largest distance a loose sheet's area centroid moved [m]; NaN: none
};

// Runs already run, by what decides their metrics: the run's scene as written (start and seed
// included), the tolerance, hold and stop_when_decided, kept as two 64-bit hashes of that text
// (a few hundred bytes a run). Any thread; at most `capacity` runs (the oldest go first).
class RunCache {
 public:
  explicit RunCache(std::size_t capacity = 20000) : capacity_(capacity) {}
  bool find(const std::string& key, RunMetrics* m) const;
  void add(const std::string& key, const RunMetrics& m);
  std::size_t size() const;
  std::uint64_t hits() const { return hits_.load(); }

 private:
  using Key = std::pair<std::uint64_t, std::uint64_t>;
  static Key key_of(const std::string& text);
  mutable std::mutex mu_;
  std::map<Key, RunMetrics> runs_;
  std::vector<Key> order_;  // insertion order, for the capacity
  std::size_t capacity_;
  mutable std::atomic<std::uint64_t> hits_{0};
};

// Runs a cell holds that are different runs: distinct starts, times distinct seeds when the
// seed changes a run (seeded); a repeated run counts once (docs/sweeps.md, "Distinct runs").
std::size_t distinct_runs(const std::vector<const RunMetrics*>& runs);
// Fewer distinct runs than this and a rate is marked ("few" in cells.csv).
inline constexpr std::size_t kFewRuns = 10;

class Sweep {
 public:
  // Throws SceneError when the grid, the starts, the shards, the tolerance, max_phi or the jobs
  // are impossible: a key given twice, an axis the starts or seeds would override.
  Sweep(const Scene& base, const SweepSpec& spec);

  std::uint64_t cells() const { return cells_; }
  // This shard's runs.
  std::uint64_t shard_runs() const;
  std::uint64_t runs() const { return runs_; }
  // Whether the base scene's seed changes a run (RobotBackend::seeded): false for an ideal
  // plant with no noise or a Box2D scene with nothing random, whose seeds repeat one run.
  bool base_seeded() const { return base_seeded_; }
  // The start of index i: uniform over a box, at rest, in V with phi <= max_phi (docs).
  BodyState start(int i) const;
  // Run r's scene: the base with its cell's grid values, its start and its seed; `m` (when
  // given) gets the run's numbers (cell, start, seed, x0).
  Scene scene_of(std::uint64_t r, RunMetrics* m = nullptr) const;
  // Runs one run (any thread).
  RunMetrics run(std::uint64_t r) const;
  // Runs this shard's runs on spec.jobs threads, but its first `skip` (done before: --resume);
  // `row` gets each result in run order (from one thread at a time) as soon as every earlier
  // one is done. Stops early when `stop` is set.
  void run_all(const std::function<void(const RunMetrics&)>& row,
               const std::atomic<bool>* stop = nullptr, std::uint64_t skip = 0) const;
  // Runs the runs of `list` (run indices, any shard's; throws std::out_of_range for one beyond
  // runs()) on spec.jobs threads, in the list's order: `row` gets each result in that order,
  // as run_all does. A run is the same whatever order it is run in (a basin map's coarse grid
  // first).
  void run_list(const std::vector<std::uint64_t>& list,
                const std::function<void(const RunMetrics&)>& row,
                const std::atomic<bool>* stop = nullptr) const;

  // runs.csv: the header and one row.
  std::string runs_header() const;
  std::string runs_row(const RunMetrics& m) const;
  // The first columns of run r's row, which say which run it is: run, cell, the grid values,
  // start, the start pose, seed (what --resume checks a kept row against).
  std::string run_identity(std::uint64_t r) const;
  // cells.csv from a whole sweep's runs (in run order).
  std::string cells_csv(const std::vector<RunMetrics>& all) const;
  // sweep.txt: what makes two shards parts of one sweep (all but `shard`), and the shard.
  std::string manifest() const;

 private:
  // Throws SceneError unless every axis value fits this scene and every cell's goal (and the
  // scene's own start) lies in V.
  void check_cells() const;
  std::string identity_row(const RunMetrics& m) const;
  // Runs scene s (run r's) to the end or until settled (or decided); `m` has its identity.
  RunMetrics run_scene(const Scene& s, RunMetrics m) const;
  double upsilon2(const Scene& s) const;
  // run_all's and run_list's loop: runs run_of(i) for i < count.
  void run_indexed(std::uint64_t count, const std::function<std::uint64_t(std::uint64_t)>& run_of,
                   const std::function<void(const RunMetrics&)>& row,
                   const std::atomic<bool>* stop) const;

  Scene base_;
  SweepSpec spec_;
  mutable std::mutex ups_mu_;
  mutable std::map<std::vector<double>, double> ups_;  // by cache_key(kAffectsNf | kAffectsSensor)
  std::uint64_t cells_ = 0, runs_ = 0;
  bool seed_axis_ = false;        // a grid axis over sim.seed
  std::uint64_t scene_hash_ = 0;  // of the base scene as written (write_scene)
  std::vector<BodyState> starts_;
  std::vector<std::string> saturation_kinds_;  // the base scene's back-end's
  bool base_seeded_ = false;
};

// ",v1,v2,...": cell `cell`'s grid values as runs.csv and cells.csv write them.
std::string cell_values(const std::vector<GridAxis>& axes, std::uint64_t cell);

// cells.csv of runs over `axes`.
std::string cells_csv(const std::vector<GridAxis>& axes, const std::vector<RunMetrics>& all);

// Two series of one sweep compared run by run (the same run index: the same cell, start and
// seed on two scenes): per cell the pairs, both success rates and their difference with
// McNemar's exact test, and the median difference of the settling times of the pairs that
// both settled with Wilcoxon's exact signed-rank test (docs/sweeps.md, "Paired comparison").
// Throws SceneError when the two do not hold the same runs.
std::string paired_csv(const std::vector<GridAxis>& axes, const std::vector<RunMetrics>& a,
                       const std::vector<RunMetrics>& b);
// Two-sided exact p-values: McNemar's test of b10 against b01 discordant pairs, and
// Wilcoxon's signed-rank test of differences (zeros dropped, ties given mid-ranks).
double mcnemar_exact_p(long long b10, long long b01);
double wilcoxon_exact_p(std::vector<double> d);

// One runs.csv row read back (the columns cells.csv needs); throws SceneError naming the file
// and line when it is not a row of `header`.
RunMetrics parse_runs_row(const std::string& header, const std::string& row,
                          const std::string& where);

}  // namespace panservo
