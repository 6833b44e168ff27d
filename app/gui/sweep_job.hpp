// A sweep (app/lib's Sweep::run_all) on a thread of its own, for the GUI's Sweep panel: started
// from the UI thread, polled once per frame, cancelled through the sweep's stop flag
// (BackgroundJob). The UI never waits for it (but a script's `wait`).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "panservo/app/background_job.hpp"
#include "panservo/app/sweep.hpp"

namespace panservo::gui {

struct SweepJobResult {
  std::shared_ptr<const Sweep> sweep;  // null when it could not start (error)
  Scene base;
  SweepSpec spec;
  std::vector<RunMetrics> runs;  // in run order; fewer than sweep->runs() when cancelled
  double seconds = 0;
  bool cancelled = false;
  bool final = true;  // a sweep has one result
  std::string error;
  std::uint64_t tag = 0;  // the caller's, given to start()
};

class SweepJob : public BackgroundJob<SweepJobResult> {
 public:
  using Result = SweepJobResult;
  // Starts a sweep of `base` (cancelling and joining the one running). The Sweep is made on the
  // job's thread (it estimates Upsilon2); its errors come back in the result.
  void start(const Scene& base, const SweepSpec& spec, std::uint64_t tag = 0);
};

}  // namespace panservo::gui
