// The Box2D back-end's section of the parameter table (docs/scenes.md, "Box2D back-end") and
// its registration as "box2d".
#include <cmath>
#include <sstream>
#include <string>

#include "box2d_backend.hpp"
#include "panservo/scene/backends.hpp"
#include "panservo/scene/section.hpp"

namespace panservo {

namespace {

using P = Param<Box2dConfig>;

constexpr std::string_view kGaits[] = {"smooth", "tripod"};

const P kBox2d[] = {
    {{.key = "sim.physics_hz",
      .def = 1000,
      .range = {10.0, 1e6},
      .unit = "Hz",
      .label = "physics rate",
      .help = "Box2D steps per second (simulated time)"},
     PANSERVO_FIELD(physics_hz)},
    {{.key = "controller.rate_hz",
      .def = 100,
      .range = {0.0, 1e6, true},
      .unit = "Hz",
      .label = "control rate",
      .help = "control ticks per second; must divide `sim.physics_hz`"},
     PANSERVO_FIELD(rate_hz)},
    {{.key = "robot.length",
      .def = 0.50,
      .range = {0.05, 10.0},
      .unit = "m",
      .label = "length",
      .help = "body box along the heading"},
     PANSERVO_FIELD(robot.length)},
    {{.key = "robot.width",
      .def = 0.40,
      .range = {0.05, 10.0},
      .unit = "m",
      .label = "width",
      .help = "body box across it"},
     PANSERVO_FIELD(robot.width)},
    {{.key = "robot.mass",
      .def = 8.5,
      .range = {0.0, 1e4, true},
      .unit = "kg",
      .label = "mass",
      .help = "body mass"},
     PANSERVO_FIELD(robot.mass)},
    {{.key = "robot.camera_mass",
      .def = 0.3,
      .range = {0.0, 100.0, true},
      .unit = "kg",
      .label = "camera mass",
      .help = "pan camera mass (a disc on the pan axis)"},
     PANSERVO_FIELD(robot.camera_mass)},
    {{.key = "robot.camera_radius",
      .def = 0.05,
      .range = {0.0, 1.0, true},
      .unit = "m",
      .label = "camera radius",
      .help = "its radius; inertia 1/2 m r^2"},
     PANSERVO_FIELD(robot.camera_radius)},
    {{.key = "robot.max_drive_force",
      .def = 40,
      .range = {0.0, 1e5, true},
      .unit = "N",
      .label = "drive force limit",
      .equation = "v1, eq. 1",
      .help = "fore-aft motor force limit"},
     PANSERVO_FIELD(robot.max_drive_force)},
    {{.key = "robot.max_yaw_torque",
      .def = 40,
      .range = {0.0, 1e5, true},
      .unit = "N m",
      .label = "yaw torque limit",
      .equation = "u2, eq. 1",
      .help = "yaw motor torque limit"},
     PANSERVO_FIELD(robot.max_yaw_torque)},
    {{.key = "robot.yaw_lever",
      .def = 0.32,
      .range = {0.0, 10.0, true},
      .unit = "m",
      .label = "yaw lever",
      .help = "traction limits the yaw torque to mu m g times this (half the body diagonal: "
              "feet at the corners)"},
     PANSERVO_FIELD(robot.yaw_lever)},
    {{.key = "robot.max_pan_torque",
      .def = 0.5,
      .range = {0.0, 1e5, true},
      .unit = "N m",
      .label = "pan torque limit",
      .equation = "v3, eq. 2",
      .help = "pan motor torque limit"},
     PANSERVO_FIELD(robot.max_pan_torque)},
    {{.key = "robot.brake_tau",
      .def = kBrakeTau,
      .range = {0.0, 100.0, true},
      .unit = "s",
      .label = "brake time constant",
      .help = "time constant of the safe command's brake"},
     PANSERVO_FIELD(robot.brake_tau)},
    {{.key = "robot.gait",
      .type = ParamType::choice,
      .def = 0,
      .choices = kGaits,
      .label = "gait",
      .help = "how the legs load the ground: `smooth` a steady force, `tripod` the alternating "
              "tripods' stance forces (docs/box2d.md, \"Gait\")"},
     PANSERVO_FIELD(robot.gait.kind)},
    {{.key = "robot.gait_amplitude",
      .def = 0.3,
      .range = {0.0, 2.0},
      .unit = "m g",
      .label = "stance force amplitude",
      .help = "tripod gait: amplitude of the fore-aft stance force, a share of the weight"},
     PANSERVO_FIELD(robot.gait.amplitude)},
    {{.key = "robot.gait_load",
      .def = 0.3,
      .range = {0.0, 1.0},
      .unit = "m g",
      .label = "stance load swing",
      .help = "tripod gait: amplitude of the normal load's swing over a stance, a share of the "
              "weight (below 1: the feet never leave the ground)"},
     PANSERVO_FIELD(robot.gait.load)},
    {{.key = "robot.stride_length",
      .def = 0.3,
      .range = {0.01, 10.0},
      .unit = "m",
      .label = "stride length",
      .help = "tripod gait: leg travel per stride; the stride frequency is the leg speed over it"},
     PANSERVO_FIELD(robot.gait.stride_length)},
    {{.key = "robot.gait_full_hz",
      .def = 2.0,
      .range = {0.01, 100.0},
      .unit = "Hz",
      .label = "full-amplitude stride rate",
      .help = "tripod gait: stride frequency at and above which the stance forces have their "
              "full amplitudes; below, they scale with its square"},
     PANSERVO_FIELD(robot.gait.full_hz)},
    {{.key = "sensor.noise",
      .def = 0,
      .range = {0.0, 10.0},
      .unit = "image units",
      .label = "y noise",
      .equation = "eq. 15",
      .help = "standard deviation of each `y_i`"},
     PANSERVO_FIELD(camera.noise)},
    {{.key = "sensor.ydot_noise",
      .def = 0,
      .range = {0.0, 100.0},
      .unit = "1/s",
      .label = "ydot noise",
      .help = "standard deviation of each `ydot_i`"},
     PANSERVO_FIELD(camera.ydot_noise)},
    {{.key = "sensor.gyro_drift",
      .def = 0,
      .range = {-10.0, 10.0},
      .unit = "rad/s",
      .label = "gyro drift",
      .help = "heading sensor drift: the controller sees `theta + drift t`"},
     PANSERVO_FIELD(camera.gyro_drift)},
    {{.key = "disturbance.force_std",
      .def = 0,
      .range = {0.0, 1e4},
      .unit = "N",
      .label = "random force [N]",
      .help = "random force on the body: stationary standard deviation per world axis",
      .flags = kLive,
      .slider = {0.0, 60.0, false}},
     PANSERVO_FIELD(random.force_std)},
    {{.key = "disturbance.torque_std",
      .def = 0,
      .range = {0.0, 1e4},
      .unit = "N m",
      .label = "random torque [N m]",
      .help = "random torque",
      .flags = kLive,
      .slider = {0.0, 10.0, false}},
     PANSERVO_FIELD(random.torque_std)},
    {{.key = "disturbance.tau",
      .def = 0.5,
      .range = {0.0, 1e4, true},
      .unit = "s",
      .label = "disturbance correlation time",
      .help = "correlation time of both (Ornstein-Uhlenbeck)"},
     PANSERVO_FIELD(random.tau)},
    {{.key = "disturbance.push",
      .type = ParamType::table_array,
      .label = "pushes",
      .help = "scripted pushes"}},
    {{.key = "disturbance.push[].t",
      .range = {0.0, 1e6},
      .unit = "s",
      .help = "start of a scripted push",
      .flags = kRequired}},
    {{.key = "disturbance.push[].duration",
      .range = {0.0, 1e6, true},
      .unit = "s",
      .help = "its length",
      .flags = kRequired}},
    {{.key = "disturbance.push[].force",
      .type = ParamType::vector,
      .size = 2,
      .unit = "N",
      .help = "force, world frame"}},
    {{.key = "disturbance.push[].torque",
      .def = 0,
      .range = {-1e4, 1e4},
      .unit = "N m",
      .help = "torque"}},
};

const ParamInfo& info(std::string_view key) {
  return entry(std::span<const P>(kBox2d), key).info;
}

void read_box2d(const SceneReader& r, Box2dConfig& c) {
  const double ratio = c.physics_hz / c.rate_hz;
  if (ratio < 1 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-9) {
    std::ostringstream os;
    os << "must divide sim.physics_hz = " << c.physics_hz << " (a whole number of physics steps"
       << " per control tick)";
    r.fail("controller.rate_hz", os.str());
  }
  for (std::size_t i = 0; i < r.count("disturbance.push"); ++i) {
    const std::string k = "disturbance.push[" + std::to_string(i) + "].";
    if (!r.has(k + "t")) r.fail(k + "t", "missing required key (start time [s])");
    if (!r.has(k + "duration")) r.fail(k + "duration", "missing required key (duration [s])");
    Push p;
    p.t = r.number(k + "t", info("disturbance.push[].t"));
    p.duration = r.number(k + "duration", info("disturbance.push[].duration"));
    const std::vector<double> f = r.vector(k + "force", info("disturbance.push[].force"));
    p.force = {f[0], f[1]};  // [0, 0] when not given
    if (!(p.force.cwiseAbs().maxCoeff() <= 1e4)) r.fail(k + "force", "must be within 1e4 N");
    p.torque = r.number(k + "torque", info("disturbance.push[].torque"));
    c.pushes.push_back(p);
  }
}

const bool kSection = register_section(
    SectionSpec<Box2dConfig>{"box2d", "Box2D back-end (docs/box2d.md)", kBox2d, &read_box2d});

BackendInstance make_box2d(const Scene& s, std::string_view arg) {
  if (!arg.empty())
    throw SceneError("box2d: takes no argument (got \"" + std::string(arg) +
                     "\"); it reads the scene's robot, terrain and disturbance keys");
  const Box2dConfig c = box2d_config(s);
  return {std::make_unique<Box2dBackend>(c), 1.0 / c.rate_hz};
}

const BackendRegistrar kRegistrar(
    "box2d",
    "the legged robot in Box2D 2.4: traction limits, slabs, obstacles, pushes, camera model "
    "(docs/box2d.md)",
    &make_box2d, "box2d");

}  // namespace

Box2dConfig box2d_config(const Scene& s) {
  (void)kSection;
  Box2dConfig c = s.section<Box2dConfig>("box2d");
  c.sensor = s.sensor;
  c.camera.frames = s.frames;
  c.start = s.initial;
  c.seed = s.sim.seed;
  c.terrain = s.terrain;
  return c;
}

// The back-end takes the live entries of its own section and of the terrain's.
std::optional<double> Box2dBackend::param(std::string_view key) const {
  if (auto v = live_value(std::span<const P>(kBox2d), cfg_, key)) return v;
  return live_value(terrain_params(), cfg_.terrain, key);
}

bool Box2dBackend::set_param(std::string_view key, double v) {
  return set_live_value(std::span<const P>(kBox2d), cfg_, key, v) ||
         set_live_value(terrain_params(), cfg_.terrain, key, v);
}

}  // namespace panservo
