// What the views draw: a plain copy of the scene's parameters and the run so far. The GUI fills
// one under its simulation mutex and draws from it while the simulation goes on.
#pragma once

#include <memory>
#include <vector>

#include "panservo/core/camera_frame.hpp"

#include "panservo/core/controller.hpp"
#include "panservo/core/runner.hpp"
#include "panservo/scene/terrain.hpp"

namespace panservo {
struct Scene;
class Trace;
}  // namespace panservo

namespace panservo::render {

struct Snapshot {
  SensorModel sensor;
  NfParams nf;  // the goal is nf.z_goal
  ControllerConfig controller;
  std::vector<Sample> trace;  // samples so far, oldest first (the trajectory and the plots)
  Sample current;             // the instant drawn (robot, camera, image); usually trace.back()
  Terrain terrain;            // patches, slabs at t = 0, obstacles
  // Pose (x, y, angle) of each slab now, in terrain.slabs order, as RobotBackend::movable_pose
  // gives it (the slab's polygon at t = 0 rotated by angle about the world origin, then moved
  // by (x, y)); empty: slabs are drawn as at t = 0.
  std::vector<Vec3> slab_poses;
  std::vector<Vec3> slab_starts;  // their poses at t = 0 (RobotBackend::movable_start)
  // The camera's latest frame (the back-end's Camera capability); null: the scene has none.
  std::shared_ptr<const CameraFrame> camera;
  double t_end = 0;      // right end of the plots' time axis [s]; 0: the time of the latest sample
  CommandLimits limits;  // the back-end's now: drawn on the command plot

  double half_fov() const;  // [rad]
};

// The parameters of a scene with an empty trace; the current sample is the back-end's state
// now with the controller's evaluation of it (as capture_current).
Snapshot snapshot_of(const Scene& scene, RobotBackend& backend, const Controller& controller);
// The same at the scene's start, with a controller of its own (Upsilon2 estimated again).
Snapshot snapshot_of(const Scene& scene);
// Replaces the trace of s by the samples of `trace` (oldest first) and its current sample by
// the newest one.
void copy_trace(const Trace& trace, Snapshot& s);

// Sets s.current to the back-end's state now with the controller's evaluation of it (not
// committed), and s.slab_poses and s.slab_starts to the back-end's movable bodies.
void capture_current(RobotBackend& backend, const Controller& controller, Snapshot& s);

}  // namespace panservo::render
