// One scene made runnable: its back-end, controller and runner, wired together.
#pragma once

#include <cstdint>
#include <string_view>

#include "panservo/core/runner.hpp"
#include "panservo/scene/backends.hpp"
#include "panservo/scene/scene.hpp"

namespace panservo {

class Session {
 public:
  // `backend_spec` overrides the scene's sim.plant (e.g. "serial:/dev/ttyUSB0@115200").
  explicit Session(const Scene& scene, std::string_view backend_spec = {});
  // With Upsilon2 given (computed once for the scene's NF and sensor, e.g. by a sweep).
  Session(const Scene& scene, std::string_view backend_spec, double upsilon2);

  const Scene& scene() const { return scene_; }
  RobotBackend& backend() { return *backend_.backend; }
  Controller& controller() { return controller_; }
  Runner& runner() { return runner_; }
  double control_dt() const { return backend_.control_dt; }
  // Control ticks in sim.duration.
  std::int64_t total_ticks() const { return ticks_; }

  // Refuses a run beyond what one run may ask for (docs/scenes.md, "Bounds of a run"): more
  // than kMaxTicks control ticks, or, with a trace, more than kMaxRows rows. Throws SceneError.
  static constexpr double kMaxTicks = 1e9, kMaxRows = 1e7;
  void check_bounds(bool with_trace) const;

  // Runs to sim.duration and samples the last instant.
  void run_to_end();

 private:
  Scene scene_;
  BackendInstance backend_;
  Controller controller_;
  std::int64_t ticks_;
  Runner runner_;
};

// Final camera error: |p - p*| [m] and |alpha - alpha*| [rad].
struct GoalError {
  double position = 0, alpha = 0;
};
GoalError goal_error(const Scene& s, const BodyState& x);

}  // namespace panservo
