#include "sim_thread.hpp"

#include "panservo/core/capabilities.hpp"
#include "panservo/scene/section.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <string_view>

namespace panservo::gui {

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

SimThread::SimThread(const std::vector<Scene>& scenes, const std::string& robot_spec)
    : n_lanes_(static_cast<int>(scenes.size())), shared_(scenes.size()) {
  lanes_.resize(scenes.size());
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    lanes_[i].scene = scenes[i];
    lanes_[i].session = std::make_unique<Session>(scenes[i], i == 0 ? robot_spec : "");
    lanes_[i].pending.reserve(4096);
    sinks_.push_back(std::make_unique<CollectSink>(lanes_[i].pending));
    lanes_[i].session->runner().add_sink(sinks_.back().get());
    // The back-end's live parameters: the table's live entries outside the core it takes.
    for (const ParamRef& p : all_params())
      if (p.info().live() && p.section->name() != "core" &&
          lanes_[i].session->backend().param(p.info().key))
        lanes_[i].live.push_back(&p.info());
    // The first frame draws the start as the simulation has it (Runner::reset evaluates it),
    // not a default sample at the origin.
    lanes_[i].session->runner().reset(scenes[i].initial);
    const auto kinds = lanes_[i].session->backend().saturation_kinds();
    lanes_[i].sat_ticks.assign(kinds.size(), 0);
    for (const char* k : kinds) shared_[i].sat_kinds.emplace_back(k);
  }
  publish();
}

SimThread::~SimThread() {
  stop_ = true;
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void SimThread::start() {
  lockstep_ = false;
  thread_ = std::thread([this] { loop(); });
}

void SimThread::advance_blocking(double sim_seconds) {
  if (!thread_.joinable()) {
    lockstep_ = true;
    thread_ = std::thread([this] { loop(); });
  }
  std::unique_lock lock(mutex_);
  lockstep_todo_ = sim_seconds;
  lockstep_done_ = false;
  cv_.notify_all();
  cv_.wait(lock, [this] { return lockstep_done_; });
}

void SimThread::send(Request r) {
  if (!thread_.joinable()) {  // not started: this thread owns the lanes
    apply(r);
    return;
  }
  std::lock_guard lock(mutex_);
  requests_.push_back(std::move(r));
  cv_.notify_all();
}

void SimThread::run_sync(const std::function<void(std::vector<Lane>&)>& fn) {
  if (!thread_.joinable()) {  // not started: this thread owns the lanes
    fn(lanes_);
    return;
  }
  std::promise<void> done;
  {
    std::lock_guard lock(mutex_);
    reads_.push_back([&](std::vector<Lane>& lanes) {
      fn(lanes);
      done.set_value();
    });
    cv_.notify_all();
  }
  done.get_future().wait();
}

void SimThread::drain(int i, LaneState& out) {
  std::lock_guard lock(mutex_);
  LaneState& s = shared_[i];
  // Samples the UI has not taken yet stay, unless the lane was reset since.
  std::vector<Sample> fresh;
  std::vector<RunEvent> events;
  std::vector<std::pair<double, double>> spans;
  if (s.generation == out.generation) {
    fresh = std::move(out.fresh);
    events = std::move(out.fresh_events);
    spans = std::move(out.fresh_spans);
  }
  spans.insert(spans.end(), s.fresh_spans.begin(), s.fresh_spans.end());
  s.fresh_spans.clear();
  fresh.insert(fresh.end(), s.fresh.begin(), s.fresh.end());
  s.fresh.clear();
  events.insert(events.end(), s.fresh_events.begin(), s.fresh_events.end());
  s.fresh_events.clear();
  out = s;
  out.fresh = std::move(fresh);
  out.fresh_events = std::move(events);
  out.fresh_spans = std::move(spans);
}

bool SimThread::run_requests() {
  std::vector<Request> todo;
  std::vector<std::function<void(std::vector<Lane>&)>> reads;
  {
    std::lock_guard lock(mutex_);
    todo.swap(requests_);
    reads.swap(reads_);
  }
  for (std::size_t i = 0; i < todo.size(); ++i) {
    // A scrub sends a seek per frame: only the newest of those queued is worth replaying to.
    const bool superseded =
        std::holds_alternative<req::Seek>(todo[i]) &&
        std::any_of(todo.begin() + static_cast<long>(i) + 1, todo.end(),
                    [](const Request& r) { return std::holds_alternative<req::Seek>(r); });
    if (!superseded) apply(todo[i]);
  }
  for (auto& fn : reads) fn(lanes_);
  return !todo.empty();
}

namespace {

template <class... F>
struct Visitor : F... {
  using F::operator()...;
};

}  // namespace

void SimThread::apply(Request& request) {
  std::vector<Lane>& lanes = lanes_;
  std::visit(Visitor{
                 [&](req::Reset& r) {
                   for (std::size_t i = 0; i < lanes.size() && i < r.starts.size(); ++i) {
                     lanes[i].scene.initial = r.starts[i];
                     lanes[i].session->runner().reset(r.starts[i]);
                     clear_run(lanes[i]);
                   }
                 },
                 [&](req::SetController& r) {
                   for (std::size_t i = 0; i < lanes.size() && i < r.configs.size(); ++i) {
                     lanes[i].scene.controller = r.configs[i];
                     lanes[i].session->controller().set_config(r.configs[i]);
                   }
                 },
                 [&](req::SetNf& r) {
                   for (std::size_t i = 0; i < lanes.size() && i < r.nf.size(); ++i) {
                     Controller& c = lanes[i].session->controller();
                     const double u = i == 0
                                          ? r.upsilon2
                                          : (r.estimate_others
                                                 ? estimate_upsilon2(lanes[i].scene.sensor, r.nf[i])
                                                 : c.upsilon2());
                     lanes[i].scene.nf = r.nf[i];
                     c.set_nf(r.nf[i], u);
                   }
                 },
                 [&](req::SetBackendParam& r) {
                   for (Lane& l : lanes) {
                     (void)set_param(l.scene, r.key, r.value);
                     l.session->backend().set_param(r.key, r.value);
                   }
                 },
                 [&](req::Shove& r) {
                   lanes[0].session->backend().drag_to(r.target ? &*r.target : nullptr);
                 },
                 [&](req::Seek& r) {
                   // The controller is run again over the recording up to t, as Run would have
                   // run it, so every view (robot, readouts, plots, trajectory) shows the same
                   // instant with the controller's own outputs. Backwards: from the start.
                   Lane& l = lanes[0];
                   Timeline* tl = l.session->backend().timeline();
                   if (!tl) return;
                   Runner& run = l.session->runner();
                   const double t = std::clamp(r.t, tl->start_time(), tl->end_time());
                   if (t < run.time()) {
                     run.reset(l.scene.initial);
                     clear_run(l);
                   }
                   // Up to the tick whose evaluation (Runner::last(), what is drawn) is at t.
                   while (run.time() < t + 0.5 * run.dt() && !tl->at_end()) step(l);
                 },
                 [&](req::RecordTrace& r) {
                   Lane& l = lanes[0];
                   Runner& run = l.session->runner();
                   if (l.recorder) {
                     run.remove_sink(l.recorder.get());
                     l.recorder->flush();
                     l.recorder.reset();
                   }
                   if (r.path.empty()) return;
                   try {
                     l.recorder = std::make_unique<CsvTraceWriter>(r.path, l.session->backend());
                     run.add_sink(l.recorder.get());
                   } catch (const std::exception& e) {
                     if (r.error) r.error->set(e.what());
                   }
                 },
             },
             request);
}

void SimThread::step(Lane& l) {
  RobotBackend& b = l.session->backend();
  Runner& run = l.session->runner();
  run.step();
  const Sample& s = run.last();  // the tick just evaluated
  const Vec2 p(s.x.p1, s.x.p2);
  // An event is kept when it is the first of its kind, or 0.25 s or 3 cm from the last one.
  auto event = [&](RunEvent::Kind k) {
    RunEvent& last = l.last_event[k];
    if (l.had_event[k] && s.t - last.t < 0.25 && (p - last.p).norm() < 0.03) return;
    if (l.events.size() >= 20000) return;
    last = {k, s.t, p};
    l.had_event[k] = true;
    l.events.push_back(last);
  };
  if (const char* sat = b.saturated()) {
    const auto kinds = b.saturation_kinds();
    for (std::size_t k = 0; k < kinds.size() && k < l.sat_ticks.size(); ++k)
      if (kinds[k] == sat || std::string_view(kinds[k]) == sat) ++l.sat_ticks[k];
    event(RunEvent::saturation);
    if (l.sat_since < 0) l.sat_since = s.t;
    l.sat_last = s.t + run.dt();
  } else if (l.sat_since >= 0) {
    if (l.spans.size() < 100000) l.spans.emplace_back(l.sat_since, l.sat_last);
    l.sat_since = -1;
  }
  const bool valid = s.out.status == Status::ok;
  if (l.valid_prev && !valid) event(RunEvent::landmark_lost);
  // eta must not increase along a run (Proposition 1). Contact noise makes it wobble, so a
  // rise is flagged each time eta doubles over its lowest value since the last flag.
  if (valid) {
    if (!l.valid_prev) l.eta_prev = s.out.eta;
    l.eta_prev = std::min(l.eta_prev, s.out.eta);
    if (s.out.eta > 2 * l.eta_prev + 1e-9) {
      event(RunEvent::eta_rise);
      l.eta_prev = s.out.eta;
    }
  }
  l.valid_prev = valid;
}

void SimThread::clear_run(Lane& l) {
  std::fill(l.sat_ticks.begin(), l.sat_ticks.end(), 0);
  l.events.clear();
  l.had_event[0] = l.had_event[1] = l.had_event[2] = false;
  l.valid_prev = false;
  l.spans.clear();
  l.sat_since = -1;
  l.pending.clear();
  ++l.generation;
}

void SimThread::tick_all() {
  for (Lane& l : lanes_) step(l);
}

void SimThread::publish() {
  std::lock_guard lock(mutex_);
  for (std::size_t i = 0; i < lanes_.size(); ++i) {
    Lane& l = lanes_[i];
    LaneState& s = shared_[i];
    if (s.generation != l.generation)
      s.fresh.clear(), s.fresh_events.clear(), s.fresh_spans.clear();
    s.fresh_spans.insert(s.fresh_spans.end(), l.spans.begin(), l.spans.end());
    l.spans.clear();
    s.sat_since = l.sat_since;
    s.generation = l.generation;
    s.fresh.insert(s.fresh.end(), l.pending.begin(), l.pending.end());
    l.pending.clear();
    s.fresh_events.insert(s.fresh_events.end(), l.events.begin(), l.events.end());
    l.events.clear();
    RobotBackend& b = l.session->backend();
    s.current = l.session->runner().last();
    s.stats = l.session->runner().stats();
    s.slab_poses.resize(b.movable_count());
    s.slab_starts.resize(b.movable_count());
    for (int k = 0; k < b.movable_count(); ++k) {
      s.slab_poses[k] = b.movable_pose(k);
      s.slab_starts[k] = b.movable_start(k);
    }
    s.limits = b.command_limits();
    const Timeline* tl = b.timeline();
    s.ended = tl && tl->at_end();
    const char* sat = b.saturated();
    s.saturated = sat ? sat : "";
    s.sat_ticks = l.sat_ticks;
    s.params.resize(l.live.size());
    for (std::size_t k = 0; k < l.live.size(); ++k)
      s.params[k] = {l.live[k], b.param(l.live[k]->key).value_or(0.0)};
  }
}

void SimThread::loop() {
  double debt = 0;  // simulated seconds owed to the wall clock
  auto last = Clock::now();
  auto rtf_since = last;
  double rtf_sim = 0;
  const double dt = lanes_[0].session->control_dt();
  while (!stop_) {
    // What a request changed (a reset, a new start, a seek) is shown at once, paused or not.
    if (run_requests()) publish();
    if (lockstep_) {
      double todo;
      {
        std::unique_lock lock(mutex_);
        cv_.wait(lock, [this] {
          return stop_ || !lockstep_done_ || !requests_.empty() || !reads_.empty();
        });
        if (stop_) break;
        if (lockstep_done_) continue;  // only requests: run them at the top of the loop
        todo = lockstep_todo_;
        lockstep_todo_ = 0;
      }
      run_requests();
      if (!paused) {
        debt += todo;  // carry the remainder so frames add up to the simulated time asked
        const long n = static_cast<long>(std::floor(debt / dt + 1e-9));
        debt -= n * dt;
        for (long k = 0; k < n; ++k) tick_all();
      }
      for (; step_requests > 0; --step_requests) tick_all();
      publish();
      std::lock_guard lock(mutex_);
      lockstep_done_ = true;
      cv_.notify_all();
      continue;
    }
    const auto now = Clock::now();
    const double wall = std::chrono::duration<double>(now - last).count();
    last = now;
    if (!paused) debt += wall * rtf;
    // Behind by more than a quarter second of wall time: drop the backlog and re-sync.
    debt = std::min(debt, std::max(0.25 * rtf, 2 * dt));
    int ticks = 0;
    for (; step_requests > 0; --step_requests) tick_all(), ++ticks;
    while (debt >= dt) {
      tick_all();
      debt -= dt;
      ++ticks;
    }
    rtf_sim += ticks * dt;
    const double span = std::chrono::duration<double>(now - rtf_since).count();
    if (span >= 0.5) {
      measured_rtf = rtf_sim / span;
      rtf_sim = 0;
      rtf_since = now;
    }
    if (ticks > 0) publish();
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, std::chrono::milliseconds(2),
                 [this] { return stop_.load() || !requests_.empty() || !reads_.empty(); });
  }
}

}  // namespace panservo::gui
