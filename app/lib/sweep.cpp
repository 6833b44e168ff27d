#include "panservo/app/sweep.hpp"
#include "panservo/scene/keys.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <random>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <tuple>

#include "panservo/app/session.hpp"
#include "panservo/scene/section.hpp"

namespace panservo {

std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

namespace {

// Appends ",text" (a CSV cell).
void add_cell(std::string& out, const std::string& text) {
  out += ',';
  out += text;
}

// The image's distance to the boundary of I: min(1 + y1, y2 - y1, y3 - y2, 1 - y3).
double margin(const Vec3& y) {
  return std::min({1 + y[0], y[1] - y[0], y[2] - y[1], 1 - y[2]});
}

// The largest distance a movable body's area centroid moved from its start; NaN with none.
double sheet_moved(const RobotBackend& b, const Terrain& t) {
  double moved = std::nan("");
  for (int i = 0; i < b.movable_count() && i < static_cast<int>(t.slabs.size()); ++i) {
    const double d =
        slab_moved(t.slabs[static_cast<std::size_t>(i)], b.movable_start(i), b.movable_pose(i));
    moved = std::isnan(moved) ? d : std::max(moved, d);
  }
  return moved;
}

}  // namespace

std::size_t distinct_runs(const std::vector<const RunMetrics*>& runs) {
  std::vector<std::pair<int, std::uint64_t>> keys;
  keys.reserve(runs.size());
  for (const RunMetrics* m : runs) keys.emplace_back(m->start, m->seeded ? m->seed : 0);
  std::sort(keys.begin(), keys.end());
  return static_cast<std::size_t>(std::unique(keys.begin(), keys.end()) - keys.begin());
}

Sweep::Sweep(const Scene& base, const SweepSpec& spec) : base_(base), spec_(spec) {
  if (!spec_.start_list.empty())
    spec_.starts = static_cast<int>(std::min<std::size_t>(spec_.start_list.size(), 1u << 30));
  if (spec_.starts < 0 || spec_.starts > 1000000)
    throw SceneError("--starts " + std::to_string(spec_.starts) + ": must be in [0, 1e6]");
  if (spec_.seeds < 1 || spec_.seeds > 1000000)
    throw SceneError("--seeds " + std::to_string(spec_.seeds) + ": must be in [1, 1e6]");
  if (spec_.shards < 1 || spec_.shard < 0 || spec_.shard >= spec_.shards)
    throw SceneError("--shard " + std::to_string(spec_.shard) + "/" + std::to_string(spec_.shards) +
                     ": K must be in 0..N-1");
  // The same checks whoever asks (the CLI, a sweep file, Python, basin).
  if (!(spec_.max_phi >= 0 && spec_.max_phi <= 1))
    throw SceneError("max_phi " + format_number(spec_.max_phi) + ": must be in [0, 1]");
  if (!(spec_.tolerance >= 1e-6 && spec_.tolerance <= 10))
    throw SceneError("tolerance " + format_number(spec_.tolerance) + ": must be in [1e-6, 10] m");
  if (spec_.jobs < 1 || spec_.jobs > kMaxJobs)
    throw SceneError("jobs " + std::to_string(spec_.jobs) + ": must be in [1, " +
                     std::to_string(kMaxJobs) + "]");
  for (std::size_t i = 0; i < spec_.axes.size(); ++i) {
    const GridAxis& a = spec_.axes[i];
    for (std::size_t j = 0; j < i; ++j)
      if (spec_.axes[j].key == a.key)
        throw SceneError("--grid " + truncated(a.spec) + ": " + a.key + " has an axis already (" +
                         truncated(spec_.axes[j].spec) + "); give its values in one --grid");
    // Every axis takes effect: the starts replace initial.*, the seeds sim.seed.
    if (a.key.rfind("initial.", 0) == 0 && spec_.starts > 0)
      throw SceneError("--grid " + truncated(a.spec) +
                       ": the starts replace the scene's initial.*; a grid over " + a.key +
                       " needs --starts 0");
    if (a.key == keys::kSimSeed) {
      if (spec_.seeds > 1)
        throw SceneError("--grid " + truncated(a.spec) + ": --seeds " +
                         std::to_string(spec_.seeds) +
                         " gives each run its own sim.seed; a grid "
                         "over sim.seed needs --seeds 1");
      seed_axis_ = true;
    }
  }
  cells_ = grid_cell_count(spec_.axes);
  check_cells();
  scene_hash_ = scene_hash(base_);
  const std::uint64_t per_cell = static_cast<std::uint64_t>(std::max(spec_.starts, 1)) *
                                 static_cast<std::uint64_t>(spec_.seeds);
  if (cells_ > (std::uint64_t{1} << 40) / per_cell)
    throw SceneError("the sweep has more than 2^40 runs");
  runs_ = cells_ * per_cell;
  // The starts, the same in every cell (common random numbers across the grid).
  if (!spec_.start_list.empty()) {
    starts_ = spec_.start_list;
  } else if (spec_.starts == 0) {
    starts_.push_back(base_.initial);
  } else {
    std::mt19937_64 rng(mix(spec_.seed));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const Vec3 g = base_.nf.z_goal;
    for (int i = 0; i < spec_.starts; ++i) {
      for (int tries = 0;; ++tries) {
        if (tries > 100000)
          throw SceneError("--starts: no start in V with phi <= " + format_number(spec_.max_phi) +
                           " in 100000 draws");
        BodyState x;
        x.p1 = g[0] - 2.0 + 4.0 * u(rng);
        x.p2 = g[1] - 3.0 + 3.0 * u(rng);
        x.alpha = g[2] - 1.0 + 2.0 * u(rng);
        x.theta = -kPi + 2 * kPi * u(rng);
        if (!in_visible_set(base_.sensor, x.z())) continue;
        if (phi_z_value(base_.sensor, base_.nf, x.z()) > spec_.max_phi) continue;
        starts_.push_back(x);
        break;
      }
    }
  }
  // The back-end's saturation kinds and whether seeds matter, from one instance of the base
  // scene.
  Session probe(base_, {}, upsilon2(base_));
  for (const char* kind : probe.backend().saturation_kinds()) saturation_kinds_.emplace_back(kind);
  base_seeded_ = probe.backend().seeded();
}

namespace {

// Why a grid over `key` would change nothing in runs of `base`: a key of a part its runs do not
// use (the serial link, Box2D on another plant, the camera with the ideal sensor); else empty.
std::string unused_key(const Scene& base, const std::vector<GridAxis>& axes,
                       const std::string& key) {
  const auto ref = find_param(key);
  if (!ref) return {};
  const std::string_view section = ref->section->name();
  const std::string& plant = base.sim.plant;
  bool camera = false;  // sensor.kind is not "ideal" in the scene or in a cell
  if (const auto kind = find_param(keys::kSensorKind))
    if (const auto v = get_param(base, keys::kSensorKind))
      camera = kind->info().choices[static_cast<std::size_t>(*v)] != "ideal";
  for (const GridAxis& a : axes) camera |= a.key == keys::kSensorKind;
  if (section == "link") return "the serial link's, which a sweep's runs do not use";
  if ((section == "box2d" || section == "terrain") && plant != "box2d")
    return "the Box2D back-end's, and the scene's sim.plant is " + plant;
  if (section == "vision" && key != keys::kSensorKind && !camera)
    return "the camera's, and the scene's sensor.kind is ideal";
  if ((ref->info().affects & kAffectsCamera) && plant == "ideal" && !camera)
    return "a camera's frame timing, and the scene's plant and sensor are ideal";
  if (key == keys::kSimDt && plant != "ideal")
    return "the ideal plant's step, and the scene's sim.plant is " + plant;
  return {};
}

}  // namespace

void Sweep::check_cells() const {
  // Each axis's values in this scene (a key of a section it has and uses).
  std::vector<GridAxis> geometry;  // the axes that move the goal, the start or V
  for (const GridAxis& a : spec_.axes) {
    if (const std::string why = unused_key(base_, spec_.axes, a.key); !why.empty())
      throw SceneError("--grid " + truncated(a.spec) + ": " + a.key + " is " + why +
                       ": the axis would change nothing");
    Scene s = base_;
    for (const double v : a.values)
      if (const std::string why = set_param(s, a.key, v); !why.empty())
        throw SceneError("--grid " + truncated(a.spec) + ": " + why);
    for (const char* prefix : {"goal.", "initial.", "beacon.", "camera."})
      if (a.key.rfind(prefix, 0) == 0) geometry.push_back(a);
  }
  // The goal (and the scene's own start) of every cell in V, as a scene file's must be.
  const std::uint64_t n = grid_cell_count(geometry);
  for (std::uint64_t c = 0; c < n; ++c) {
    const Scene s = apply_grid_cell(base_, geometry, c);
    const char* what = !in_visible_set(s.sensor, s.nf.z_goal) ? "the goal"
                       : spec_.starts == 0 && !in_visible_set(s.sensor, s.initial.z())
                           ? "the scene's start"
                           : nullptr;
    if (!what) continue;
    std::string where;
    for (const auto& [key, v] : grid_cell(geometry, c))
      where += (where.empty() ? "" : ", ") + key + " = " + format_number(v);
    throw SceneError("--grid: the cell with " + where + ": " + what +
                     " is outside the visible set V (docs/model.md)");
  }
}

// Upsilon2 depends on the NF and the sensor only: estimated once per distinct value of the
// entries that affect them.
double Sweep::upsilon2(const Scene& s) const {
  const std::vector<double> key =
      cache_key(core_params(), static_cast<const SceneConfig&>(s), kAffectsNf | kAffectsSensor);
  {
    std::lock_guard lock(ups_mu_);
    if (const auto it = ups_.find(key); it != ups_.end()) return it->second;
  }
  const double u = estimate_upsilon2(s.sensor, s.nf);
  std::lock_guard lock(ups_mu_);
  ups_.emplace(key, u);
  return u;
}

BodyState Sweep::start(int i) const {
  return starts_[static_cast<std::size_t>(i)];
}

Scene Sweep::scene_of(std::uint64_t r, RunMetrics* m) const {
  RunMetrics local;
  if (!m) m = &local;
  m->run = r;
  m->seed_index = static_cast<int>(r % static_cast<std::uint64_t>(spec_.seeds));
  const std::uint64_t rest = r / static_cast<std::uint64_t>(spec_.seeds);
  const std::uint64_t n_starts = starts_.size();
  m->start = static_cast<int>(rest % n_starts);
  m->cell = rest / n_starts;
  Scene s = apply_grid_cell(base_, spec_.axes, m->cell);
  // The scene's own start (and a grid over initial.*), or the sweep's start.
  if (spec_.starts > 0) s.initial = starts_[static_cast<std::size_t>(m->start)];
  // The scene's own seed (and a grid over sim.seed), or the run's.
  if (!seed_axis_ && !(spec_.seeds == 1 && spec_.starts == 0))
    s.sim.seed = mix(spec_.seed ^ mix(r + 1)) >> 12;
  m->seed = s.sim.seed;
  m->x0 = s.initial;
  return s;
}

RunCache::Key RunCache::key_of(const std::string& text) {
  std::uint64_t fnv = 0xcbf29ce484222325ull;  // FNV-1a, beside the library's own hash
  for (const char c : text) fnv = (fnv ^ static_cast<unsigned char>(c)) * 0x100000001b3ull;
  return {std::hash<std::string>{}(text), mix(fnv)};
}

bool RunCache::find(const std::string& key, RunMetrics* m) const {
  const Key k = key_of(key);
  std::lock_guard lock(mu_);
  const auto it = runs_.find(k);
  if (it == runs_.end()) return false;
  *m = it->second;
  ++hits_;
  return true;
}

void RunCache::add(const std::string& key, const RunMetrics& m) {
  const Key k = key_of(key);
  std::lock_guard lock(mu_);
  if (!runs_.emplace(k, m).second) return;
  order_.push_back(k);
  if (order_.size() > capacity_) {
    const std::size_t drop = order_.size() - capacity_;
    for (std::size_t i = 0; i < drop; ++i) runs_.erase(order_[i]);
    order_.erase(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(drop));
  }
}

std::size_t RunCache::size() const {
  std::lock_guard lock(mu_);
  return runs_.size();
}

RunMetrics Sweep::run(std::uint64_t r) const {
  RunMetrics m;
  const Scene s = scene_of(r, &m);
  std::string key;
  if (spec_.cache) {
    char settings[96];
    std::snprintf(settings, sizeof settings, "\ntolerance %.17g hold %.17g decided %d",
                  spec_.tolerance, spec_.hold, spec_.stop_when_decided ? 1 : 0);
    key = scene_identity(s) + settings;
    RunMetrics kept;
    if (spec_.cache->find(key, &kept)) {
      // The same run, numbered as this sweep numbers it.
      std::tie(kept.run, kept.cell, kept.start, kept.seed_index, kept.seed, kept.x0) =
          std::tie(m.run, m.cell, m.start, m.seed_index, m.seed, m.x0);
      return kept;
    }
  }
  m = run_scene(s, m);
  if (spec_.cache) spec_.cache->add(key, m);
  return m;
}

RunMetrics Sweep::run_scene(const Scene& s, RunMetrics m) const {
  Session session(s, {}, upsilon2(s));
  Runner& run = session.runner();
  const double dt = session.control_dt();
  const std::int64_t ticks = session.total_ticks();
  const double tol = spec_.tolerance;
  double inside_since = -1, min_margin = 1e300, effort = 0;
  std::int64_t saturated = 0, k = 0;
  std::vector<std::int64_t> by_kind(saturation_kinds_.size(), 0);
  for (; k < ticks; ++k) {
    run.step();
    const Sample& smp = run.last();
    const Command& u = smp.out.cmd;
    effort += (u.v1 * u.v1 + u.v3 * u.v3 + u.u2 * u.u2) * dt;
    if (smp.valid) min_margin = std::min(min_margin, margin(smp.y));
    if (const char* kind = session.backend().saturated()) {
      ++saturated;
      for (std::size_t j = 0; j < by_kind.size(); ++j)
        if (saturation_kinds_[j] == kind) ++by_kind[j];
    }
    const GoalError e = goal_error(s, smp.x);
    const bool inside = e.position <= tol && e.alpha <= 0.05;
    if (!inside) {
      inside_since = -1;
    } else if (inside_since < 0) {
      inside_since = smp.t;
    }
    // Settled: inside the tolerance for `hold` seconds and nearly at rest; the run stops.
    if (inside_since >= 0 && smp.t - inside_since >= spec_.hold && std::abs(smp.x.u1) < 0.01 &&
        std::abs(smp.x.alphadot) < 0.01)
      break;
    // A landmark lost once, the run cannot converge: its basin outcome is decided.
    if (spec_.stop_when_decided && run.stats().landmark_lost > 0) break;
  }
  const RunStats& st = run.stats();
  const GoalError e = goal_error(s, session.backend().state());
  m.final_error = e.position;
  m.final_alpha_error = e.alpha;
  m.settling_time = inside_since >= 0 ? inside_since : std::nan("");
  m.converged = inside_since >= 0 && st.landmark_lost == 0 && e.position <= tol;
  m.max_phi = st.max_phi;
  m.max_eta_rise = st.max_eta_increase;
  m.landmark_lost = st.landmark_lost;
  const auto share = [&](std::int64_t n) {
    return st.ticks > 0 ? static_cast<double>(n) / static_cast<double>(st.ticks) : 0.0;
  };
  m.saturated_share = share(saturated);
  for (const std::int64_t n : by_kind) m.saturated_by_kind.push_back(share(n));
  m.effort = effort;
  m.min_margin = min_margin < 1e300 ? min_margin : std::nan("");
  m.t_end = session.backend().time();
  m.seeded = session.backend().seeded();
  m.sheet_moved = sheet_moved(session.backend(), s.terrain);
  return m;
}

std::uint64_t Sweep::shard_runs() const {
  const auto k = static_cast<std::uint64_t>(spec_.shard),
             n = static_cast<std::uint64_t>(spec_.shards);
  return (runs_ - k + n - 1) / n;
}

void Sweep::run_all(const std::function<void(const RunMetrics&)>& row,
                    const std::atomic<bool>* stop, std::uint64_t skip) const {
  // This shard's runs from the `skip`-th on, in order.
  const auto n = static_cast<std::uint64_t>(spec_.shards);
  const std::uint64_t first = static_cast<std::uint64_t>(spec_.shard) + skip * n;
  const std::uint64_t count = first < runs_ ? (runs_ - first + n - 1) / n : 0;
  run_indexed(
      count, [&](std::uint64_t i) { return first + i * n; }, row, stop);
}

void Sweep::run_list(const std::vector<std::uint64_t>& list,
                     const std::function<void(const RunMetrics&)>& row,
                     const std::atomic<bool>* stop) const {
  for (const std::uint64_t r : list)
    if (r >= runs_)
      throw std::out_of_range("run_list: run " + std::to_string(r) + " of a sweep of " +
                              std::to_string(runs_) + " runs");
  run_indexed(
      list.size(), [&](std::uint64_t i) { return list[static_cast<std::size_t>(i)]; }, row, stop);
}

void Sweep::run_indexed(std::uint64_t count,
                        const std::function<std::uint64_t(std::uint64_t)>& run_of,
                        const std::function<void(const RunMetrics&)>& row,
                        const std::atomic<bool>* stop) const {
  // Runs run_of(0), run_of(1), ...: workers take the next i, at most `window` ahead of the
  // first one not yet handed out, so memory does not grow with the run count; results are
  // handed out in order of i. The first exception of any worker (a failed write in `row`, a
  // thread that cannot start) stops the others and is rethrown here.
  const auto threads = static_cast<int>(std::min<std::uint64_t>(
      static_cast<std::uint64_t>(spec_.jobs), std::max<std::uint64_t>(count, 1)));
  const std::uint64_t window = 4 * static_cast<std::uint64_t>(threads);
  std::map<std::uint64_t, RunMetrics> done;  // finished, waiting for an earlier one
  std::uint64_t next = 0, written = 0;
  std::exception_ptr failure;
  std::mutex mu;
  std::condition_variable cv;
  const auto halted = [&] { return failure || (stop && stop->load()); };
  const auto fail = [&](std::exception_ptr e) {
    std::lock_guard lock(mu);
    if (!failure) failure = std::move(e);
    cv.notify_all();
  };
  auto work = [&] {
    try {
      for (;;) {
        std::uint64_t i;
        {
          std::unique_lock lock(mu);
          // `stop` is set by a signal handler, which cannot notify: looked at every 50 ms.
          while (!halted() && next < count && next >= written + window)
            cv.wait_for(lock, std::chrono::milliseconds(50));
          if (halted() || next >= count) return;
          i = next++;
        }
        RunMetrics m = run(run_of(i));
        std::lock_guard lock(mu);
        if (failure) return;
        done.emplace(i, std::move(m));
        for (auto it = done.begin(); it != done.end() && it->first == written;
             it = done.erase(it), ++written)
          row(it->second);
        cv.notify_all();
      }
    } catch (...) {
      fail(std::current_exception());
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < threads; ++j) {
    try {
      pool.emplace_back(work);
    } catch (const std::system_error& e) {
      fail(std::make_exception_ptr(
          std::runtime_error("cannot start thread " + std::to_string(j + 1) + " of " +
                             std::to_string(threads) + " (" + e.what() + "): ask for fewer jobs")));
      break;
    }
  }
  work();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

// ",v1,v2,...": the cell's grid values (a choice by its name).
std::string cell_values(const std::vector<GridAxis>& axes, std::uint64_t cell) {
  std::string out;
  const auto values = grid_cell(axes, cell);
  for (std::size_t k = 0; k < values.size(); ++k) {
    const ParamInfo& info = *axes[k].info;
    const double v = values[k].second;
    add_cell(out, info.type == ParamType::choice
                      ? std::string(info.choices[static_cast<std::size_t>(v)])
                      : format_number(v));
  }
  return out;
}

std::string Sweep::runs_header() const {
  std::string h = "run,cell";
  for (const GridAxis& a : spec_.axes) add_cell(h, a.key);
  h += ",start,p1_0,p2_0,theta_0,alpha_0,seed,converged,settling_time,final_error,"
       "final_alpha_error,max_phi,max_eta_rise,landmark_lost,saturated_share";
  for (const std::string& kind : saturation_kinds_) {
    std::string col = "sat_" + kind;
    std::replace(col.begin(), col.end(), ' ', '_');
    add_cell(h, col);
  }
  h += ",effort,min_margin,t_end,seeded,sheet_moved";
  return h;
}

// A row's first columns, which say which run it is: run,cell,grid values,start,pose,seed.
std::string Sweep::identity_row(const RunMetrics& m) const {
  std::string r = std::to_string(m.run);
  add_cell(r, std::to_string(m.cell));
  r += cell_values(spec_.axes, m.cell);
  add_cell(r, std::to_string(m.start));
  for (double v : {m.x0.p1, m.x0.p2, m.x0.theta, m.x0.alpha}) add_cell(r, format_number(v));
  add_cell(r, std::to_string(m.seed));
  return r;
}

std::string Sweep::run_identity(std::uint64_t r) const {
  RunMetrics m;
  scene_of(r, &m);
  return identity_row(m);
}

std::string Sweep::runs_row(const RunMetrics& m) const {
  std::string r = identity_row(m);
  add_cell(r, m.converged ? "1" : "0");
  for (double v : {m.settling_time, m.final_error, m.final_alpha_error, m.max_phi, m.max_eta_rise})
    add_cell(r, format_number(v));
  add_cell(r, std::to_string(m.landmark_lost));
  add_cell(r, format_number(m.saturated_share));
  for (const double v : m.saturated_by_kind) add_cell(r, format_number(v));
  for (double v : {m.effort, m.min_margin, m.t_end}) add_cell(r, format_number(v));
  add_cell(r, m.seeded ? "1" : "0");
  add_cell(r, format_number(m.sheet_moved));
  return r;
}

std::string Sweep::cells_csv(const std::vector<RunMetrics>& all) const {
  return panservo::cells_csv(spec_.axes, all);
}

std::string Sweep::manifest() const {
  std::string m = "# panservo sweep manifest (docs/sweeps.md); sweep merge checks it\n";
  m += "version = 1\nscene = " + std::to_string(scene_hash_) + "\ngrid =";
  for (const GridAxis& a : spec_.axes) m += " " + a.spec;
  m += "\nstarts = " + std::to_string(spec_.starts) + "\nseeds = " + std::to_string(spec_.seeds) +
       "\nseed = " + std::to_string(spec_.seed) + "\nmax_phi = " + format_number(spec_.max_phi) +
       "\ntolerance = " + format_number(spec_.tolerance) + "\nruns = " + std::to_string(runs_) +
       "\nshards = " + std::to_string(spec_.shards) + "\nshard = " + std::to_string(spec_.shard) +
       "\n";
  return m;
}

std::string cells_csv(const std::vector<GridAxis>& axes, const std::vector<RunMetrics>& all) {
  std::string out = "cell";
  for (const GridAxis& a : axes) add_cell(out, a.key);
  out +=
      ",runs,distinct_runs,note,converged,success_rate,success_lo95,success_hi95,lost_rate,"
      "settling_median,settling_lo95,settling_hi95,settling_p90,worst_final_error,max_eta_rise,"
      "effort_mean,sheet_moved_median\n";
  std::map<std::uint64_t, std::vector<const RunMetrics*>> by_cell;
  for (const RunMetrics& m : all) by_cell[m.cell].push_back(&m);
  for (const auto& [cell, runs] : by_cell) {
    const double n_all = static_cast<double>(runs.size());
    double ok = 0, lost = 0, worst = 0, eta = 0, effort = 0;
    std::vector<double> settle, moved;
    for (const RunMetrics* m : runs) {
      ok += m->converged;
      lost += m->landmark_lost > 0;
      worst = std::max(worst, m->final_error);
      eta = std::max(eta, m->max_eta_rise);
      effort += m->effort;
      if (m->converged) settle.push_back(m->settling_time);
      if (!std::isnan(m->sheet_moved)) moved.push_back(m->sheet_moved);
    }
    // Wilson's 95 % interval of the success rate, on the distinct runs only: a run repeated
    // with a seed that changes nothing is one observation.
    const std::size_t distinct = distinct_runs(runs);
    const double z = 1.959963984540054, p = ok / n_all, n = static_cast<double>(distinct);
    const double c = (p + z * z / (2 * n)) / (1 + z * z / n);
    const double h = z * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n);
    std::sort(settle.begin(), settle.end());
    auto q = [&](double f) {
      if (settle.empty()) return std::nan("");
      return settle[static_cast<std::size_t>(std::ceil(f * static_cast<double>(settle.size()))) -
                    (f > 0 ? 1 : 0)];
    };
    // A distribution-free 95 % interval of the median: the order statistics j and k (1-based)
    // with j = n/2 - 1.96 sqrt(n)/2, k = n/2 + 1 + 1.96 sqrt(n)/2 (the normal approximation
    // of the binomial count below the median); NaN with fewer than 6 settled runs.
    double med_lo = std::nan(""), med_hi = std::nan("");
    if (settle.size() >= 6) {
      const double m = static_cast<double>(settle.size()), w = z * std::sqrt(m) / 2;
      const auto j = static_cast<std::size_t>(std::max(1.0, std::floor(m / 2 - w)));
      const auto k = static_cast<std::size_t>(std::min(m, std::ceil(m / 2 + 1 + w)));
      med_lo = settle[j - 1];
      med_hi = settle[k - 1];
    }
    std::sort(moved.begin(), moved.end());
    const double moved_median = moved.empty()
                                    ? std::nan("")
                                    : (moved[(moved.size() - 1) / 2] + moved[moved.size() / 2]) / 2;
    std::string note;
    if (distinct < runs.size()) note = "repeats";
    if (distinct < kFewRuns) note += note.empty() ? "few" : ";few";
    out += std::to_string(cell);
    out += cell_values(axes, cell);
    add_cell(out, std::to_string(runs.size()));
    add_cell(out, std::to_string(distinct));
    add_cell(out, note.empty() ? "ok" : note);
    for (double v : {ok, p, std::max(0.0, c - h), std::min(1.0, c + h), lost / n_all, q(0.5),
                     med_lo, med_hi, q(0.9), worst, eta, effort / n_all, moved_median})
      add_cell(out, format_number(v));
    out += '\n';
  }
  return out;
}

double mcnemar_exact_p(long long b10, long long b01) {
  const long long n = b10 + b01, k = std::min(b10, b01);
  if (n == 0) return 1;
  // 2 P(X <= k), X ~ Binomial(n, 1/2), summed in logs.
  double p = 0;
  for (long long i = 0; i <= k; ++i)
    p += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) -
                  static_cast<double>(n) * std::log(2.0));
  return std::min(1.0, 2 * p);
}

double wilcoxon_exact_p(std::vector<double> d) {
  d.erase(std::remove(d.begin(), d.end(), 0.0), d.end());
  const std::size_t n = d.size();
  if (n == 0) return 1;
  // Doubled mid-ranks of |d| (whole numbers), W+ the sum over positive d.
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t i, std::size_t j) { return std::abs(d[i]) < std::abs(d[j]); });
  std::vector<long long> rank2(n);
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j + 1 < n && std::abs(d[order[j + 1]]) == std::abs(d[order[i]])) ++j;
    for (std::size_t k = i; k <= j; ++k) rank2[order[k]] = static_cast<long long>(i + j + 2);
    i = j + 1;
  }
  long long total = 0, w = 0;
  for (std::size_t i = 0; i < n; ++i) {
    total += rank2[i];
    if (d[i] > 0) w += rank2[i];
  }
  if (total > 4000000) {  // n beyond ~1400: the normal approximation (ties in the variance)
    double var = 0;
    for (const long long r : rank2) var += static_cast<double>(r) * static_cast<double>(r) / 4;
    const double z = (static_cast<double>(w) - static_cast<double>(total) / 2) / std::sqrt(var);
    return std::min(1.0, std::erfc(std::abs(z) / std::sqrt(2.0)));
  }
  // Under H0 each sign is +/- with probability 1/2: the distribution of W+ by dynamic
  // programming over the ranks (exact with ties, as the ranks are whole when doubled).
  std::vector<double> dist(static_cast<std::size_t>(total) + 1, 0.0);
  dist[0] = 1;
  long long reach = 0;
  for (std::size_t i = 0; i < n; ++i) {
    reach += rank2[i];
    for (long long s = reach; s >= rank2[i]; --s)
      dist[static_cast<std::size_t>(s)] = 0.5 * dist[static_cast<std::size_t>(s)] +
                                          0.5 * dist[static_cast<std::size_t>(s - rank2[i])];
    for (long long s = rank2[i] - 1; s >= 0; --s) dist[static_cast<std::size_t>(s)] *= 0.5;
  }
  const long long lo = std::min(w, total - w);
  double p = 0;
  for (long long s = 0; s <= lo; ++s) p += dist[static_cast<std::size_t>(s)];
  return std::min(1.0, 2 * p);
}

std::string paired_csv(const std::vector<GridAxis>& axes, const std::vector<RunMetrics>& a,
                       const std::vector<RunMetrics>& b) {
  if (a.size() != b.size())
    throw SceneError("paired: the series hold " + std::to_string(a.size()) + " and " +
                     std::to_string(b.size()) + " runs");
  std::string out = "cell";
  for (const GridAxis& ax : axes) add_cell(out, ax.key);
  out +=
      ",pairs,a_success_rate,b_success_rate,success_diff,a_only,b_only,mcnemar_p,"
      "settled_pairs,settling_diff_median,wilcoxon_p\n";
  std::map<std::uint64_t, std::vector<std::size_t>> by_cell;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].run != b[i].run || a[i].cell != b[i].cell || a[i].start != b[i].start ||
        a[i].seed != b[i].seed)
      throw SceneError("paired: run " + std::to_string(a[i].run) +
                       " is not the same start and seed in both series");
    by_cell[a[i].cell].push_back(i);
  }
  for (const auto& [cell, idx] : by_cell) {
    long long ok_a = 0, ok_b = 0, a_only = 0, b_only = 0;
    std::vector<double> diff;
    for (const std::size_t i : idx) {
      ok_a += a[i].converged;
      ok_b += b[i].converged;
      a_only += a[i].converged && !b[i].converged;
      b_only += b[i].converged && !a[i].converged;
      if (a[i].converged && b[i].converged) diff.push_back(b[i].settling_time - a[i].settling_time);
    }
    const double n = static_cast<double>(idx.size());
    std::vector<double> sorted = diff;
    std::sort(sorted.begin(), sorted.end());
    const double med = sorted.empty()
                           ? std::nan("")
                           : (sorted[(sorted.size() - 1) / 2] + sorted[sorted.size() / 2]) / 2;
    out += std::to_string(cell);
    out += cell_values(axes, cell);
    add_cell(out, std::to_string(idx.size()));
    for (double v : {ok_a / n, ok_b / n, (ok_b - ok_a) / n}) add_cell(out, format_number(v));
    add_cell(out, std::to_string(a_only));
    add_cell(out, std::to_string(b_only));
    add_cell(out, format_number(mcnemar_exact_p(a_only, b_only)));
    add_cell(out, std::to_string(diff.size()));
    add_cell(out, format_number(med));
    add_cell(out, format_number(wilcoxon_exact_p(diff)));
    out += '\n';
  }
  return out;
}

RunMetrics parse_runs_row(const std::string& header, const std::string& row,
                          const std::string& where) {
  const std::vector<std::string> h = split_fields(header, ','), c = split_fields(row, ',');
  if (c.size() != h.size())
    throw SceneError(where + ": " + std::to_string(c.size()) + " columns, the header has " +
                     std::to_string(h.size()));
  const auto get = [&](const char* name) {
    const auto it = std::find(h.begin(), h.end(), name);
    if (it == h.end()) throw SceneError(where + ": no column " + name);
    const std::string& text = c[static_cast<std::size_t>(it - h.begin())];
    if (text == "nan") return std::nan("");
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0')
      throw SceneError(where + ": column " + name + ": '" + text + "' is not a number");
    return v;
  };
  RunMetrics m;
  m.run = static_cast<std::uint64_t>(get("run"));
  m.cell = static_cast<std::uint64_t>(get("cell"));
  m.converged = get("converged") != 0;
  m.settling_time = get("settling_time");
  m.final_error = get("final_error");
  m.max_eta_rise = get("max_eta_rise");
  m.effort = get("effort");
  m.landmark_lost = static_cast<int>(get("landmark_lost"));
  m.start = static_cast<int>(get("start"));
  m.seed = static_cast<std::uint64_t>(get("seed"));
  // Columns added later: a runs.csv without them counts every run as distinct.
  const auto has = [&](const char* name) { return std::find(h.begin(), h.end(), name) != h.end(); };
  m.seeded = !has("seeded") || get("seeded") != 0;
  m.sheet_moved = has("sheet_moved") ? get("sheet_moved") : std::nan("");
  return m;
}

}  // namespace panservo
