// A sweep (app/lib's Sweep::run_all) on a thread of its own, for the GUI's Sweep panel and its
// basin overlay: started from the UI thread, polled once per frame, cancelled through the
// sweep's stop flag. The UI never waits for it (but a script's `wait`).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "panservo/app/sweep.hpp"

namespace panservo::gui {

class SweepJob {
 public:
  struct Result {
    std::shared_ptr<const Sweep> sweep;  // null when it could not start (error)
    Scene base;
    SweepSpec spec;
    std::vector<RunMetrics> runs;  // in run order; fewer than sweep->runs() when cancelled
    double seconds = 0;
    bool cancelled = false;
    std::string error;
    std::uint64_t tag = 0;  // the caller's, given to start()
  };

  SweepJob() = default;
  SweepJob(const SweepJob&) = delete;
  SweepJob& operator=(const SweepJob&) = delete;
  ~SweepJob();

  // Starts a sweep of `base` (cancelling and joining the one running). The Sweep is made on the
  // job's thread (it estimates Upsilon2); its errors come back in the result.
  void start(const Scene& base, const SweepSpec& spec, std::uint64_t tag = 0);
  // Asks the running sweep to stop (the runs in progress finish).
  void cancel() { stop_ = true; }
  // Started and its result not taken yet.
  bool busy() const { return thread_.joinable(); }
  bool cancelling() const { return stop_.load(); }
  std::uint64_t tag() const { return tag_; }
  std::uint64_t done() const { return done_.load(); }
  std::uint64_t total() const { return total_.load(); }
  // The result once the sweep has ended (joins its thread); nothing while it runs.
  std::optional<Result> take();
  // Blocks until the sweep has ended, at most timeout_s; false on time-out.
  bool wait(double timeout_s);

 private:
  void join();

  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> done_{0}, total_{0};
  std::uint64_t tag_ = 0;
  std::mutex mu_;
  std::condition_variable cv_;
  bool ended_ = false;
  Result result_;
};

}  // namespace panservo::gui
