// A computation on a thread of its own (the GUI's sweeps and basin maps): started and polled
// from one thread, cancelled through its stop flag, its results (coarse ones, then the final
// one) taken in order. Nothing waits for it but wait().
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace panservo {

// Result has `double seconds` (set here: from start() to the result) and `bool final` (the
// job's last result).
template <class Result>
class BackgroundJob {
 public:
  // What the work gets: the stop flag to pass on, its progress, and post() for each result.
  struct Context {
    const std::atomic<bool>& stop;
    std::atomic<std::uint64_t>& done;
    std::atomic<std::uint64_t>& total;
    std::function<void(Result)> post;
  };

  BackgroundJob() = default;
  BackgroundJob(const BackgroundJob&) = delete;
  BackgroundJob& operator=(const BackgroundJob&) = delete;
  ~BackgroundJob() {
    cancel();
    if (thread_.joinable()) thread_.join();
  }

  // Asks the running work to stop (the runs in progress finish).
  void cancel() { stop_ = true; }
  // Started and its final result not taken yet.
  bool busy() const { return thread_.joinable(); }
  bool cancelling() const { return stop_.load(); }
  // Work done and to do (0 until the work knows).
  std::uint64_t done() const { return done_.load(); }
  std::uint64_t total() const { return total_.load(); }
  // The oldest result not taken yet (the final one joins the thread); nothing when there is
  // none yet.
  std::optional<Result> take() {
    std::unique_lock lock(mu_);
    if (results_.empty()) return std::nullopt;
    Result r = std::move(results_.front());
    results_.pop_front();
    lock.unlock();
    if (r.final && thread_.joinable()) thread_.join();  // its last act was to hand this out
    return r;
  }
  // Blocks until the final result is there (taken or not), at most timeout_s; false on
  // time-out.
  bool wait(double timeout_s) {
    if (!thread_.joinable()) return true;
    std::unique_lock lock(mu_);
    return cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [this] { return ended_; });
  }

 protected:
  // Runs work on a new thread, after cancelling and joining the one running. The work posts
  // one result with final set, last; if it returns or throws without, a final result (with
  // the exception's text as its error, where Result has one) is posted for it.
  void run(std::function<void(Context&)> work) {
    cancel();
    if (thread_.joinable()) thread_.join();
    stop_ = false;
    done_ = 0;
    total_ = 0;
    {
      std::lock_guard lock(mu_);
      results_.clear();
      ended_ = false;
    }
    thread_ = std::thread([this, work = std::move(work)] {
      const auto t0 = std::chrono::steady_clock::now();
      Context c{stop_, done_, total_, [&](Result r) {
                  r.seconds =
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                  std::lock_guard lock(mu_);
                  ended_ = ended_ || r.final;
                  results_.push_back(std::move(r));
                  cv_.notify_all();
                }};
      std::string failure;
      try {
        work(c);
      } catch (const std::exception& e) {
        failure = e.what();
      } catch (...) {
        failure = "unknown exception";
      }
      {
        std::lock_guard lock(mu_);
        if (ended_) return;
      }
      Result r{};
      r.final = true;
      if constexpr (requires { r.error = failure; })
        r.error = failure.empty() ? "no result" : failure;
      c.post(std::move(r));
    });
  }

 private:
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> done_{0}, total_{0};
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Result> results_;
  bool ended_ = false;
};

}  // namespace panservo
