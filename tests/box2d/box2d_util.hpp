// Shared by the Box2D back-end's tests and its measurement programs: load a scene, run it to
// the end, and watch the back-end's extra columns on every control tick.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "panservo/app/session.hpp"
#include "panservo/scene/scene.hpp"

namespace panservo::test {

inline std::string scene_path(const std::string& name) {
  return std::string(PANSERVO_SOURCE_DIR) + "/assets/scenes/" + name;
}

inline int extra_index(const RobotBackend& b, const char* name) {
  for (int i = 0; i < b.extra_count(); ++i)
    if (std::strcmp(b.extra_name(i), name) == 0) return i;
  return -1;
}

// What one run did, read on every control tick.
struct RunSummary {
  GoalError final_error;
  // Root mean square of the camera's distance to the goal over the last kTail seconds: under a
  // disturbance that never stops, "converged" means staying near the goal, not one instant.
  double tail_rms = 0;
  int landmark_lost = 0;
  std::int64_t invalid_ticks = 0;
  double max_abs_slip = 0;   // "slip" column [m/s]
  double max_abs_v_lat = 0;  // "v_lat" column [m/s]
  int ticks_on_slab = 0;
  std::vector<Vec3> final_movable;
  bool finite = true;  // every command finite
};

inline constexpr double kTail = 5.0;  // [s]

inline RunSummary run_scene(const Scene& scene) {
  Session s(scene);
  RobotBackend& b = s.backend();
  const int i_slip = extra_index(b, "slip"), i_vlat = extra_index(b, "v_lat"),
            i_slab = extra_index(b, "slab");
  RunSummary r;
  std::vector<double> ex(static_cast<std::size_t>(std::max(1, b.extra_count())));
  double tail_sum = 0;
  int tail_n = 0;
  for (std::int64_t k = 0; k < s.total_ticks(); ++k) {
    s.runner().step();
    if (b.time() > scene.sim.duration - kTail - 1e-9) {
      const double d = goal_error(scene, b.state()).position;
      tail_sum += d * d;
      ++tail_n;
    }
    const Command& u = s.runner().last().out.cmd;
    r.finite = r.finite && std::isfinite(u.v1) && std::isfinite(u.v3) && std::isfinite(u.u2);
    b.extras(ex.data());
    if (i_slip >= 0) r.max_abs_slip = std::max(r.max_abs_slip, std::abs(ex[i_slip]));
    if (i_vlat >= 0) r.max_abs_v_lat = std::max(r.max_abs_v_lat, std::abs(ex[i_vlat]));
    if (i_slab >= 0 && ex[i_slab] >= 0) ++r.ticks_on_slab;
  }
  s.runner().finish();
  r.final_error = goal_error(scene, b.state());
  r.tail_rms = tail_n > 0 ? std::sqrt(tail_sum / tail_n) : r.final_error.position;
  r.landmark_lost = s.runner().stats().landmark_lost;
  r.invalid_ticks = s.runner().stats().invalid_ticks;
  for (int i = 0; i < b.movable_count(); ++i) r.final_movable.push_back(b.movable_pose(i));
  return r;
}

}  // namespace panservo::test
