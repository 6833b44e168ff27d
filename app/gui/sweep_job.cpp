#include "sweep_job.hpp"

#include <chrono>

namespace panservo::gui {

SweepJob::~SweepJob() {
  cancel();
  join();
}

void SweepJob::join() {
  if (thread_.joinable()) thread_.join();
}

void SweepJob::start(const Scene& base, const SweepSpec& spec, std::uint64_t tag) {
  cancel();
  join();
  stop_ = false;
  done_ = 0;
  total_ = 0;
  tag_ = tag;
  {
    std::lock_guard lock(mu_);
    ended_ = false;
    result_ = Result{};
  }
  thread_ = std::thread([this, base, spec, tag] {
    Result r;
    r.base = base;
    r.spec = spec;
    r.tag = tag;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      // Every cell's scene is checked here, on this thread: a value the scene refuses would
      // otherwise throw on one of the sweep's workers.
      const std::uint64_t cells = grid_cell_count(spec.axes);
      for (std::uint64_t c = 0; c < cells; ++c) (void)apply_grid_cell(base, spec.axes, c);
      auto sweep = std::make_shared<const Sweep>(base, spec);
      total_ = sweep->shard_runs();
      r.runs.reserve(static_cast<std::size_t>(sweep->shard_runs()));
      sweep->run_all(
          [&](const RunMetrics& m) {
            r.runs.push_back(m);
            ++done_;
          },
          &stop_);
      r.sweep = std::move(sweep);
      r.cancelled = r.runs.size() < total_.load();
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::lock_guard lock(mu_);
    result_ = std::move(r);
    ended_ = true;
    cv_.notify_all();
  });
}

std::optional<SweepJob::Result> SweepJob::take() {
  if (!thread_.joinable()) return std::nullopt;
  {
    std::lock_guard lock(mu_);
    if (!ended_) return std::nullopt;
  }
  join();
  std::lock_guard lock(mu_);
  ended_ = false;
  return std::move(result_);
}

bool SweepJob::wait(double timeout_s) {
  if (!thread_.joinable()) return true;
  std::unique_lock lock(mu_);
  return cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [this] { return ended_; });
}

}  // namespace panservo::gui
