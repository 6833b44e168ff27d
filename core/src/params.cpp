#include "panservo/core/params.hpp"

#include <array>
#include <charconv>
#include <cmath>

namespace panservo {

namespace {

using P = Param<SceneConfig>;

// Every physical value has a finite range: what a robot of this kind can be, with room to spare,
// and what the arithmetic of the model and the physics stays exact in.
constexpr ParamRange kGain{0.0, 1e6, true};

constexpr std::string_view kNfKinds[] = {"new", "kr"};
constexpr std::string_view kNfKindLabels[] = {"new (eq. 18)", "KR (eq. 17)"};
constexpr std::string_view kOrientations[] = {"smooth", "nonsmooth"};
constexpr std::string_view kOrientationLabels[] = {"smooth (eq. 7)", "non-smooth"};
constexpr std::string_view kGraphErrors[] = {"feedforward", "pd"};
constexpr std::string_view kGraphErrorLabels[] = {"feedforward (eq. 9)", "PD"};
constexpr std::string_view kAngles[] = {"lifted", "atan2"};
constexpr std::string_view kAngleLabels[] = {"lifted (continuous)", "literal atan2"};

// constexpr: built by the compiler into read-only data (flash on a microcontroller), not at
// start-up into RAM.
constexpr P kCore[] = {
    {{.key = "beacon.half_spacing",
      .def = 1.0,
      .range = {0.0, 1e3, true},
      .unit = "m",
      .label = "h",
      .equation = "eq. 15",
      .help = "`h`: the features are at world `(-h, 0)`, `(0, 0)`, `(h, 0)`",
      .affects = kAffectsSensor},
     PANSERVO_FIELD(half_spacing)},
    {{.key = "camera.half_fov_deg",
      .def = 45.0,
      .range = {0.0, 90.0, true, true},
      .unit = "deg",
      .label = "half field of view",
      .equation = "eq. 15",
      .help = "half the horizontal field of view; `y = X / (D tan(half_fov))`",
      .affects = kAffectsSensor},
     PANSERVO_FIELD(half_fov_deg)},
    {{.key = "goal.p",
      .type = ParamType::vector,
      .size = 2,
      .unit = "m",
      .label = "goal p",
      .equation = "eq. 18",
      .help = "`(p1*, p2*)`, must lie in V with `goal.alpha`",
      .affects = kAffectsNf,
      .flags = kRequired},
     field([](auto& c) { return std::tie(c.nf.z_goal[0], c.nf.z_goal[1]); })},
    {{.key = "goal.alpha",
      .def = 0.0,
      .range = {-1e3, 1e3},
      .unit = "rad",
      .label = "goal alpha",
      .equation = "eq. 18",
      .help = "`alpha*`, the camera's world pan angle at the goal",
      .affects = kAffectsNf},
     PANSERVO_FIELD(nf.z_goal[2])},
    {{.key = "nf.kind",
      .type = ParamType::choice,
      .def = 0,
      .choices = kNfKinds,
      .choice_labels = kNfKindLabels,
      .label = "kind",
      .equation = "eqs. 17, 18",
      .help = "eq. 18 (`phi = sigma(gamma / sigma(beta / eps))`) or Koditschek-Rimon eq. 17",
      .affects = kAffectsNf,
      .flags = kLive},
     PANSERVO_FIELD(nf.kind)},
    {{.key = "nf.eps",
      .def = 0.1,
      .range = {0.0, 1e6, true},
      .label = "eps",
      .equation = "eq. 18",
      .help = "`eps` of eq. 18",
      .affects = kAffectsNf,
      .flags = kLive,
      .slider = {1e-3, 1.0, true}},
     PANSERVO_FIELD(nf.eps)},
    {{.key = "nf.k",
      .def = 2.0,
      .range = {1.0, 100.0},
      .label = "k (KR)",
      .equation = "eq. 17",
      .help = "`k` of eq. 17",
      .affects = kAffectsNf,
      .flags = kLive,
      .slider = {1.0, 8.0, false}},
     PANSERVO_FIELD(nf.k)},
    {{.key = "nf.alpha_weight",
      .def = 1.0,
      .range = {0.0, 1e6, true},
      .label = "alpha weight",
      .equation = "eq. 18",
      .help = "`w_alpha` in `gamma`",
      .affects = kAffectsNf,
      .flags = kLive,
      .slider = {0.05, 20.0, true}},
     PANSERVO_FIELD(nf.alpha_weight)},
    {{.key = "controller.k0",
      .def = 3.0,
      .range = kGain,
      .unit = "1/s",
      .label = "k0",
      .equation = "eq. 7",
      .help = "orientation gain",
      .affects = kAffectsController,
      .flags = kLive | kWire,
      .slider = {0.05, 50.0, true}},
     PANSERVO_FIELD(controller.gains.k0)},
    {{.key = "controller.k1",
      .def = 2.0,
      .range = kGain,
      .unit = "1/s",
      .label = "k1",
      .equation = "eq. 9",
      .help = "graph-error gain",
      .affects = kAffectsController,
      .flags = kLive | kWire,
      .slider = {0.05, 50.0, true}},
     PANSERVO_FIELD(controller.gains.k1)},
    {{.key = "controller.eps_angle",
      .def = 0.05,
      .range = {0.0, 1e3, true},
      .label = "eps_angle",
      .equation = "eq. 5",
      .help = "saturation of eq. 5",
      .affects = kAffectsController,
      .flags = kLive | kWire,
      .slider = {1e-4, 1.0, true}},
     PANSERVO_FIELD(controller.gains.eps_angle)},
    {{.key = "controller.kp",
      .def = 1.0,
      .range = kGain,
      .label = "kp (pd)",
      .equation = "Section III-B",
      .help = "PD variant: `d = kp f - kd zdot`",
      .affects = kAffectsController,
      .flags = kLive | kWire,
      .slider = {0.01, 50.0, true}},
     PANSERVO_FIELD(controller.gains.kp)},
    {{.key = "controller.kd",
      .def = 2.0,
      .range = kGain,
      .label = "kd (pd)",
      .equation = "Section III-B",
      .help = "PD variant: `d = kp f - kd zdot`",
      .affects = kAffectsController,
      .flags = kLive | kWire,
      .slider = {0.01, 50.0, true}},
     PANSERVO_FIELD(controller.gains.kd)},
    {{.key = "controller.orientation",
      .type = ParamType::choice,
      .def = 0,
      .choices = kOrientations,
      .choice_labels = kOrientationLabels,
      .label = "orientation",
      .equation = "eq. 7",
      .help = "eq. 7, or the switching law of Section III-B",
      .affects = kAffectsController,
      .flags = kLive | kWire},
     PANSERVO_FIELD(controller.orientation)},
    {{.key = "controller.graph_error",
      .type = ParamType::choice,
      .def = 0,
      .choices = kGraphErrors,
      .choice_labels = kGraphErrorLabels,
      .label = "graph error",
      .equation = "eq. 9",
      .help = "eq. 9, or `d = kp f - kd zdot`",
      .affects = kAffectsController,
      .flags = kLive | kWire},
     PANSERVO_FIELD(controller.graph_error)},
    {{.key = "controller.angle",
      .type = ParamType::choice,
      .def = 0,
      .choices = kAngles,
      .choice_labels = kAngleLabels,
      .label = "angle of Pf",
      .equation = "eq. 5",
      .help = "angle of `Pf` in eq. 5: continuous in time, or the literal `atan2` (jumps; see "
              "docs/controller.md)",
      .affects = kAffectsController,
      .flags = kLive | kWire},
     PANSERVO_FIELD(controller.angle)},
    {{.key = "initial.p",
      .type = ParamType::vector,
      .size = 2,
      .unit = "m",
      .label = "start p",
      .help = "body (and camera) position; with `initial.alpha` must lie in V",
      .affects = kAffectsPlant,
      .flags = kRequired},
     field([](auto& c) { return std::tie(c.initial.p1, c.initial.p2); })},
    {{.key = "initial.theta",
      .range = {-1e3, 1e3},
      .unit = "rad",
      .label = "start theta",
      .equation = "eq. 1",
      .help = "heading",
      .affects = kAffectsPlant,
      .flags = kRequired},
     PANSERVO_FIELD(initial.theta)},
    {{.key = "initial.alpha",
      .range = {-1e3, 1e3},
      .unit = "rad",
      .label = "start alpha",
      .equation = "eq. 2",
      .help = "camera pan angle, world coordinates",
      .affects = kAffectsPlant,
      .flags = kRequired},
     PANSERVO_FIELD(initial.alpha)},
    {{.key = "initial.u1",
      .def = 0.0,
      .range = {-20.0, 20.0},
      .unit = "m/s",
      .label = "start u1",
      .equation = "eq. 1",
      .help = "forward speed",
      .affects = kAffectsPlant},
     PANSERVO_FIELD(initial.u1)},
    {{.key = "initial.alphadot",
      .def = 0.0,
      .range = {-100.0, 100.0},
      .unit = "rad/s",
      .label = "start alphadot",
      .equation = "eq. 2",
      .help = "pan rate",
      .affects = kAffectsPlant},
     PANSERVO_FIELD(initial.alphadot)},
    {{.key = "sim.plant",
      .type = ParamType::text,
      .def_text = "ideal",
      .label = "plant",
      .help = "robot back-end: `\"ideal\"` (eqs. 1-4, RK4), `\"box2d\"`, ... "
              "(`panservo sim --help` lists them)",
      .affects = kAffectsPlant},
     PANSERVO_FIELD(sim.plant)},
    {{.key = "sim.dt",
      .def = 0.002,
      .range = {1e-6, 1.0},
      .unit = "s",
      .label = "dt",
      .help = "integration step of the ideal plant (and its controller period)",
      .affects = kAffectsPlant},
     PANSERVO_FIELD(sim.dt)},
    {{.key = "sim.duration",
      .def = 20.0,
      .range = {0.0, 1e6, true},
      .unit = "s",
      .label = "duration",
      .help = "simulated time",
      .affects = kAffectsPlant},
     PANSERVO_FIELD(sim.duration)},
    {{.key = "sim.sample_every",
      .def = 0.01,
      .range = {0.0, 1e6, true},
      .unit = "s",
      .label = "sample every",
      .help = "trace row period; a whole multiple of the controller period",
      .affects = kAffectsPlant},
     PANSERVO_FIELD(sim.sample_every)},
    {{.key = "sim.seed",
      .type = ParamType::integer,
      .def = 0,
      .range = {0.0, 9007199254740992.0},  // 2^53: every whole number below is a double
      .label = "seed",
      .help = "seed of the random disturbances and sensor noise",
      .affects = kAffectsPlant},
     PANSERVO_FIELD(sim.seed)},
    {{.key = "sensor.camera_hz",
      .def = 30,
      .range = {0.0, 1e5, true},
      .unit = "Hz",
      .label = "camera rate",
      .help = "frame rate of the Box2D plant's camera and of the vision camera; a frame is held "
              "until the next (zero-order hold)",
      .affects = kAffectsPlant | kAffectsCamera},
     PANSERVO_FIELD(frames.rate_hz)},
    {{.key = "sensor.latency",
      .def = 0,
      .range = {0.0, 10.0},
      .unit = "s",
      .label = "latency",
      .help = "from capture to the controller (exposure and processing)",
      .affects = kAffectsPlant | kAffectsCamera},
     PANSERVO_FIELD(frames.latency)},
    {{.key = "disturbance.fore",
      .def = 0.0,
      .range = {-1e4, 1e4},
      .unit = "m/s^2",
      .label = "fore-aft acceleration",
      .equation = "eq. 1",
      .help = "ideal plant only: constant acceleration `d` added to the fore-aft dynamics, "
              "`u1dot = v1 + d` (Box2D's are `disturbance.force_std` and the pushes)",
      .affects = kAffectsPlant},
     PANSERVO_FIELD(ideal_disturbance.fore)},
    {{.key = "disturbance.pan",
      .def = 0.0,
      .range = {-1e4, 1e4},
      .unit = "rad/s^2",
      .label = "pan acceleration",
      .equation = "eq. 2",
      .help = "ideal plant only: constant acceleration `w` added to the pan, "
              "`alphaddot = v3 + w`",
      .affects = kAffectsPlant},
     PANSERVO_FIELD(ideal_disturbance.pan)},
    {{.key = "disturbance.fore_std",
      .def = 0.0,
      .range = {0.0, 1e4},
      .unit = "m/s^2",
      .label = "random fore-aft acceleration",
      .equation = "eq. 1",
      .help = "ideal plant only: random part of `d`, Ornstein-Uhlenbeck, stationary standard "
              "deviation (seeded by `sim.seed`)",
      .affects = kAffectsPlant},
     PANSERVO_FIELD(ideal_disturbance.fore_std)},
    {{.key = "disturbance.pan_std",
      .def = 0.0,
      .range = {0.0, 1e4},
      .unit = "rad/s^2",
      .label = "random pan acceleration",
      .equation = "eq. 2",
      .help = "ideal plant only: random part of `w`, as `disturbance.fore_std`",
      .affects = kAffectsPlant},
     PANSERVO_FIELD(ideal_disturbance.pan_std)},
    {{.key = "disturbance.accel_tau",
      .def = 0.5,
      .range = {0.0, 1e4, true},
      .unit = "s",
      .label = "random acceleration correlation time",
      .help = "ideal plant only: correlation time of both random parts (Box2D's is "
              "`disturbance.tau`)",
      .affects = kAffectsPlant},
     PANSERVO_FIELD(ideal_disturbance.tau)},
};

// As std::ostream's default (%g, precision 6) without pulling iostreams into a firmware build.
std::string show_number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 6);
  return std::string(buf, r.ptr);
}

}  // namespace

bool ParamRange::contains(double v) const {
  if (!std::isfinite(v)) return false;
  return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
}

std::string ParamRange::describe(double v) const {
  if (!std::isfinite(v)) return "must be finite";
  if (lo_open ? v <= lo : v < lo) {
    if (lo == 0 && lo_open) return "must be positive";
    return std::string("must be ") + (lo_open ? "> " : ">= ") + show_number(lo);
  }
  if (hi_open ? v >= hi : v > hi)
    return std::string("must be ") + (hi_open ? "< " : "<= ") + show_number(hi);
  return {};
}

int ParamInfo::choice_index(std::string_view name) const {
  for (std::size_t i = 0; i < choices.size(); ++i)
    if (choices[i] == name) return static_cast<int>(i);
  return -1;
}

bool ParamInfo::accepts(double v) const {
  if (type == ParamType::choice)
    return std::isfinite(v) && v >= 0 && v < static_cast<double>(choices.size()) &&
           v == std::floor(v);
  if (type == ParamType::integer && v != std::floor(v)) return false;
  return range.contains(v);
}

std::string ParamInfo::check(double v) const {
  if (accepts(v)) return {};
  if (!std::isfinite(v)) return "must be finite";
  if (type == ParamType::choice) {
    std::string known;
    for (std::string_view c : choices)
      known += (known.empty() ? "\"" : ", \"") + std::string(c) + "\"";
    return "must be one of " + known;
  }
  if (type == ParamType::integer && v != std::floor(v)) return "must be a whole number";
  return range.describe(v);
}

std::span<const Param<SceneConfig>> core_params() {
  return kCore;
}

const Param<SceneConfig>* find_core_param(std::string_view key) {
  return find_entry(core_params(), key);
}

const Param<SceneConfig>& core_param(std::string_view key) {
  return entry(core_params(), key);
}

std::vector<double> nf_cache_key(const NfParams& nf) {
  SceneConfig c;
  c.nf = nf;
  return cache_key(core_params(), c, kAffectsNf);
}

std::span<const Param<SceneConfig>* const> wire_params() {
  // A fixed array, not a vector: no heap for a robot's first HELLO.
  struct Wire {
    std::array<const P*, std::size(kCore)> p{};
    std::size_t n = 0;
  };
  static const Wire wire = [] {
    Wire w;
    for (const P& p : kCore)
      if (p.info.flags & kWire) w.p[w.n++] = &p;
    return w;
  }();
  return {wire.p.data(), wire.n};
}

}  // namespace panservo
