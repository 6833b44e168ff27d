// The Box2D back-end's scene keys (docs/scenes.md, "Box2D back-end"), read and validated.
#include <cmath>
#include <sstream>
#include <string>

#include "box2d_backend.hpp"
#include "panservo/app/registry.hpp"
#include "panservo/app/scene.hpp"

namespace panservo {

namespace {

const bool kKeys = [] {
  register_scene_keys({
      {"robot.length", KeyType::number},
      {"robot.width", KeyType::number},
      {"robot.mass", KeyType::number},
      {"robot.camera_mass", KeyType::number},
      {"robot.camera_radius", KeyType::number},
      {"robot.max_drive_force", KeyType::number},
      {"robot.max_yaw_torque", KeyType::number},
      {"robot.yaw_lever", KeyType::number},
      {"robot.max_pan_torque", KeyType::number},
      {"robot.brake_tau", KeyType::number},
      {"sensor.camera_hz", KeyType::number},
      {"sensor.latency", KeyType::number},
      {"sensor.noise", KeyType::number},
      {"sensor.ydot_noise", KeyType::number},
      {"sensor.gyro_drift", KeyType::number},
      {"disturbance.force_std", KeyType::number},
      {"disturbance.torque_std", KeyType::number},
      {"disturbance.tau", KeyType::number},
      {"disturbance.push", KeyType::table_array},
      {"disturbance.push[].t", KeyType::number},
      {"disturbance.push[].duration", KeyType::number},
      {"disturbance.push[].force", KeyType::array},
      {"disturbance.push[].torque", KeyType::number},
      {"sim.physics_hz", KeyType::number},
      {"controller.rate_hz", KeyType::number},
      // The terrain's keys are registered with their reader, app/lib/terrain.cpp.
  });
  return true;
}();

double nonneg(const Scene& s, std::string_view key, double def) {
  return s.number(key, def, 0.0, 1e300);
}

Vec2 vec2(const Scene& s, const std::string& key) {
  const toml::node* n = s.find(key);
  if (!n) s.fail(key, nullptr, "missing required key (an array [x, y])");
  const toml::array* a = n->as_array();
  if (!a || a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number())
    s.fail(key, n, "expected an array of 2 numbers [x, y]");
  const Vec2 v((*a)[0].value_or(0.0), (*a)[1].value_or(0.0));
  if (!v.allFinite()) s.fail(key, n, "must be finite");
  return v;
}

}  // namespace

Box2dConfig read_box2d_config(const Scene& s) {
  (void)kKeys;
  Box2dConfig c;
  c.sensor = s.sensor;
  c.start = s.initial;
  c.seed = s.sim.seed;

  RobotParams& r = c.robot;
  r.length = s.positive("robot.length", r.length);
  r.width = s.positive("robot.width", r.width);
  r.mass = s.positive("robot.mass", r.mass);
  r.camera_mass = s.positive("robot.camera_mass", r.camera_mass);
  r.camera_radius = s.positive("robot.camera_radius", r.camera_radius);
  r.max_drive_force = s.positive("robot.max_drive_force", r.max_drive_force);
  r.max_yaw_torque = s.positive("robot.max_yaw_torque", r.max_yaw_torque);
  r.yaw_lever = s.positive("robot.yaw_lever", r.yaw_lever);
  r.max_pan_torque = s.positive("robot.max_pan_torque", r.max_pan_torque);
  r.brake_tau = s.positive("robot.brake_tau", r.brake_tau);
  // Box2D's polygon skin and slop are about 1 cm: a smaller body would be mostly skin.
  if (r.length < 0.05) s.fail("robot.length", s.find("robot.length"), "must be at least 0.05 m");
  if (r.width < 0.05) s.fail("robot.width", s.find("robot.width"), "must be at least 0.05 m");

  c.physics_hz = s.number("sim.physics_hz", c.physics_hz, 10.0, 1e6);
  c.rate_hz = s.number("controller.rate_hz", c.rate_hz, 0.0, 1e6, true);
  const double ratio = c.physics_hz / c.rate_hz;
  if (ratio < 1 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-9) {
    std::ostringstream os;
    os << "must divide sim.physics_hz = " << c.physics_hz << " (a whole number of physics steps"
       << " per control tick)";
    s.fail("controller.rate_hz", s.find("controller.rate_hz"), os.str());
  }

  CameraParams& cam = c.camera;
  cam.rate_hz = s.positive("sensor.camera_hz", cam.rate_hz);
  cam.latency = s.number("sensor.latency", cam.latency, 0.0, 10.0);
  cam.noise = nonneg(s, "sensor.noise", cam.noise);
  cam.ydot_noise = nonneg(s, "sensor.ydot_noise", cam.ydot_noise);
  cam.gyro_drift = s.number("sensor.gyro_drift", cam.gyro_drift);

  c.random.force_std = nonneg(s, "disturbance.force_std", c.random.force_std);
  c.random.torque_std = nonneg(s, "disturbance.torque_std", c.random.torque_std);
  c.random.tau = s.positive("disturbance.tau", c.random.tau);
  if (const toml::node* n = s.find("disturbance.push"))
    for (std::size_t i = 0; i < n->as_array()->size(); ++i) {
      const std::string k = "disturbance.push[" + std::to_string(i) + "].";
      if (!s.find(k + "t")) s.fail(k + "t", nullptr, "missing required key (start time [s])");
      if (!s.find(k + "duration"))
        s.fail(k + "duration", nullptr, "missing required key (duration [s])");
      Push p;
      p.t = s.number(k + "t", 0.0, 0.0, 1e300);
      p.duration = s.positive(k + "duration", 0.0);
      p.force = s.find(k + "force") ? vec2(s, k + "force") : Vec2::Zero();
      p.torque = s.number(k + "torque", 0.0);
      c.pushes.push_back(p);
    }

  c.terrain = read_terrain(s);
  return c;
}

namespace {

BackendInstance make_box2d(const Scene& s, std::string_view arg) {
  if (!arg.empty())
    throw SceneError("box2d: takes no argument (got \"" + std::string(arg) +
                     "\"); it reads the scene's robot, terrain and disturbance keys");
  Box2dConfig c;
  try {
    c = read_box2d_config(s);
  } catch (const SceneError&) {
    // toml++ drops source positions when a table is copied, and the scene reaches back-ends
    // as a copy: read the text again so the refusal names the line.
    if (s.source == "<default scene>")
      (void)read_box2d_config(parse_scene(default_scene_text(), s.source, s.overrides));
    else
      (void)read_box2d_config(load_scene_file(s.source, s.overrides));
    throw;
  }
  auto b = std::make_unique<Box2dBackend>(c);
  return {std::move(b), 1.0 / c.rate_hz};
}

const BackendRegistrar kRegistrar(
    "box2d",
    "the legged robot in Box2D 2.4: traction limits, slabs, obstacles, pushes, camera model "
    "(docs/box2d.md)",
    &make_box2d);

}  // namespace

}  // namespace panservo
