#include "panservo/render/snapshot.hpp"

#include <cmath>

#include "panservo/core/capabilities.hpp"
#include "panservo/core/plant.hpp"
#include "panservo/scene/scene.hpp"

namespace panservo::render {

double Snapshot::half_fov() const {
  return std::atan(sensor.tan_half_fov);
}

Snapshot snapshot_of(const Scene& scene, RobotBackend& backend, const Controller& controller) {
  Snapshot s;
  s.sensor = scene.sensor;
  s.nf = scene.nf;
  s.controller = scene.controller;
  s.terrain = scene.terrain;
  s.t_end = scene.sim.duration;
  capture_current(backend, controller, s);
  return s;
}

Snapshot snapshot_of(const Scene& scene) {
  IdealPlant start(scene.sensor, scene.initial);
  return snapshot_of(scene, start, make_controller(scene));
}

void copy_trace(const Trace& trace, Snapshot& s) {
  s.trace.resize(trace.size());
  for (std::size_t i = 0; i < trace.size(); ++i) s.trace[i] = trace[i];
  if (trace.size() > 0) s.current = trace.back();
}

void capture_current(RobotBackend& backend, const Controller& controller, Snapshot& s) {
  const Measurement m = backend.measure();
  s.current.t = backend.time();
  s.current.x = backend.state();
  s.current.y = m.y;
  s.current.valid = m.valid;
  s.current.out = controller.evaluate(m);
  s.current.extra = {};
  s.limits = backend.command_limits();
  s.slab_poses.clear();
  s.slab_starts.clear();
  for (int i = 0; i < backend.movable_count(); ++i) {
    s.slab_poses.push_back(backend.movable_pose(i));
    s.slab_starts.push_back(backend.movable_start(i));
  }
  s.camera.reset();
  if (Camera* cam = backend.camera()) {
    auto f = std::make_shared<CameraFrame>();
    if (cam->latest_frame(*f)) s.camera = std::move(f);
  }
}

}  // namespace panservo::render
