#include "panservo/app/scene.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "panservo/app/registry.hpp"

namespace panservo {

namespace {

std::map<std::string, KeyType, std::less<>>& schema() {
  static std::map<std::string, KeyType, std::less<>> keys = {
      {"beacon.half_spacing", KeyType::number},
      {"camera.half_fov_deg", KeyType::number},
      {"goal.p", KeyType::array},
      {"goal.alpha", KeyType::number},
      {"nf.kind", KeyType::string},
      {"nf.eps", KeyType::number},
      {"nf.k", KeyType::number},
      {"nf.alpha_weight", KeyType::number},
      {"controller.orientation", KeyType::string},
      {"controller.graph_error", KeyType::string},
      {"controller.angle", KeyType::string},
      {"controller.k0", KeyType::number},
      {"controller.k1", KeyType::number},
      {"controller.eps_angle", KeyType::number},
      {"controller.kp", KeyType::number},
      {"controller.kd", KeyType::number},
      {"initial.p", KeyType::array},
      {"initial.theta", KeyType::number},
      {"initial.alpha", KeyType::number},
      {"initial.u1", KeyType::number},
      {"initial.alphadot", KeyType::number},
      {"sim.plant", KeyType::string},
      {"sim.dt", KeyType::number},
      {"sim.duration", KeyType::number},
      {"sim.sample_every", KeyType::number},
      {"sim.seed", KeyType::integer},
  };
  return keys;
}

const char* type_name(KeyType t) {
  switch (t) {
    case KeyType::number:
      return "a number";
    case KeyType::integer:
      return "an integer";
    case KeyType::string:
      return "a string";
    case KeyType::boolean:
      return "true or false";
    case KeyType::array:
      return "an array";
    case KeyType::table_array:
      return "an array of tables";
  }
  return "?";
}

bool has_type(const toml::node& n, KeyType t) {
  switch (t) {
    case KeyType::number:
      return n.is_number();
    case KeyType::integer:
      return n.is_integer();
    case KeyType::string:
      return n.is_string();
    case KeyType::boolean:
      return n.is_boolean();
    case KeyType::array:
      return n.is_array();
    case KeyType::table_array:
      return n.is_array_of_tables();
  }
  return false;
}

// A value as the user wrote it (shortest round-trip form for floats).
std::string show(const toml::node& n) {
  if (const auto* a = n.as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < a->size(); ++i) out += (i ? ", " : "") + show((*a)[i]);
    return out + "]";
  }
  std::ostringstream os;
  if (n.is_floating_point()) {
    os.precision(15);
    os << n.value_or(0.0);
  } else {
    n.visit([&](const auto& v) { os << v; });
  }
  return os.str();
}

// Refuses any key the schema does not list, or a value of the wrong type.
void check_keys(const Scene& s, const toml::table& t, const std::string& prefix) {
  for (const auto& [k, node] : t) {
    const std::string path =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    const auto it = schema().find(path);
    if (it != schema().end()) {
      if (!has_type(node, it->second))
        s.fail(path, &node, std::string("expected ") + type_name(it->second));
      if (it->second == KeyType::table_array)
        for (const auto& e : *node.as_array()) check_keys(s, *e.as_table(), path + "[]");
      continue;
    }
    if (const toml::table* sub = node.as_table()) {
      check_keys(s, *sub, path);
      continue;
    }
    s.fail(path, &node, "unknown key (see docs/scenes.md)");
  }
}

// Applies "key=value": value is TOML (1.5, "kr", [0, -2]) or else taken as a bare string.
void apply_override(toml::table& root, const std::string& ov) {
  const auto eq = ov.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError("--set " + ov + ": expected key=value, e.g. --set controller.k0=4");
  const std::string key = ov.substr(0, eq), text = ov.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    parsed.insert("v", text);
  }
  toml::table* t = &root;
  std::string_view rest = key;
  for (auto dot = rest.find('.'); dot != std::string_view::npos; dot = rest.find('.')) {
    const std::string part(rest.substr(0, dot));
    rest.remove_prefix(dot + 1);
    toml::node* n = t->get(part);
    if (!n) n = &t->insert(part, toml::table{}).first->second;
    t = n->as_table();
    if (!t) throw SceneError("--set " + ov + ": " + part + " is not a table");
  }
  t->insert_or_assign(std::string(rest), std::move(*parsed.get("v")));
}

template <class E>
E choice(const Scene& s, std::string_view key, E def,
         std::initializer_list<std::pair<std::string_view, E>> options) {
  const toml::node* n = s.find(key);
  if (!n) return def;
  const std::string v = n->value_or(std::string());
  std::string known;
  for (const auto& [name, e] : options) {
    if (v == name) return e;
    known += (known.empty() ? "\"" : ", \"") + std::string(name) + "\"";
  }
  s.fail(key, n, "must be one of " + known);
}

Vec2 point(const Scene& s, std::string_view key) {
  const toml::node* n = s.find(key);
  if (!n) s.fail(key, nullptr, "missing required key");
  const toml::array& a = *n->as_array();
  if (a.size() != 2 || !a[0].is_number() || !a[1].is_number())
    s.fail(key, n, "expected an array of 2 numbers [x, y]");
  const Vec2 p(a[0].value_or(0.0), a[1].value_or(0.0));
  if (!p.allFinite()) s.fail(key, n, "must be finite");
  return p;
}

double required(const Scene& s, std::string_view key) {
  if (!s.find(key)) s.fail(key, nullptr, "missing required key");
  return s.number(key, 0.0);
}

std::string why_not_visible(const SensorModel& m, const Vec3& z) {
  const FeatureFrame<double> f = feature_frame(m, z[0], z[1], z[2]);
  const Vec3 y = c(m, z);
  std::ostringstream os;
  os.precision(4);
  os << "outside the visible set: image y = (" << y[0] << ", " << y[1] << ", " << y[2] << ")";
  if (!(f.D[0] > 0 && f.D[1] > 0 && f.D[2] > 0))
    os << ", a feature is behind the camera";
  else if (!(y[0] < y[1] && y[1] < y[2]))
    os << ", the camera sees the beacon's back (needs p2 < 0)";
  else
    os << ", a feature is outside the field of view (needs -1 < y1 < y2 < y3 < 1)";
  return os.str();
}

void read(Scene& s) {
  const double h = s.positive("beacon.half_spacing", 1.0);
  s.half_fov_deg = s.number("camera.half_fov_deg", 45.0, 0.0, 90.0, true, true);
  s.sensor = SensorModel::from_degrees(h, s.half_fov_deg);

  const Vec2 goal = point(s, "goal.p");
  s.nf.z_goal = {goal[0], goal[1], s.number("goal.alpha", 0.0)};
  s.nf.kind = choice(s, "nf.kind", NfKind::eq18, {{"new", NfKind::eq18}, {"kr", NfKind::kr}});
  s.nf.eps = s.positive("nf.eps", 0.1);
  s.nf.k = s.number("nf.k", 2.0, 1.0, 1e300);
  s.nf.alpha_weight = s.positive("nf.alpha_weight", 1.0);

  ControllerConfig& c = s.controller;
  c.orientation = choice(s, "controller.orientation", Orientation::smooth,
                         {{"smooth", Orientation::smooth}, {"nonsmooth", Orientation::nonsmooth}});
  c.graph_error = choice(s, "controller.graph_error", GraphError::feedforward,
                         {{"feedforward", GraphError::feedforward}, {"pd", GraphError::pd}});
  c.angle = choice(s, "controller.angle", AngleMode::lifted,
                   {{"lifted", AngleMode::lifted}, {"atan2", AngleMode::atan2}});
  c.gains.k0 = s.positive("controller.k0", 3.0);
  c.gains.k1 = s.positive("controller.k1", 2.0);
  c.gains.eps_angle = s.positive("controller.eps_angle", 0.05);
  c.gains.kp = s.positive("controller.kp", 1.0);
  c.gains.kd = s.positive("controller.kd", 2.0);

  const Vec2 p0 = point(s, "initial.p");
  s.initial = {p0[0],
               p0[1],
               required(s, "initial.theta"),
               required(s, "initial.alpha"),
               s.number("initial.u1", 0.0),
               s.number("initial.alphadot", 0.0)};

  const toml::node* plant = s.find("sim.plant");
  s.sim.plant = plant ? plant->value_or(std::string()) : "ideal";
  // A plant may carry an argument: "serial:/dev/ttyUSB0@115200", "replay:run.csv".
  if (!find_backend(s.sim.plant.substr(0, s.sim.plant.find(':'))))
    s.fail("sim.plant", plant, "unknown plant; known: " + backend_names());
  s.sim.dt = s.number("sim.dt", 0.002, 0.0, 1.0, true);
  s.sim.duration = s.positive("sim.duration", 20.0);
  s.sim.sample_every = s.positive("sim.sample_every", 0.01);
  if (const toml::node* seed = s.find("sim.seed")) {
    if (seed->value_or(std::int64_t{-1}) < 0) s.fail("sim.seed", seed, "must be >= 0");
    s.sim.seed = static_cast<std::uint64_t>(seed->value_or(std::int64_t{0}));
  }

  if (!in_visible_set(s.sensor, s.nf.z_goal))
    s.fail("goal.p", s.find("goal.p"), "the goal is " + why_not_visible(s.sensor, s.nf.z_goal));
  const Vec3 z0 = s.initial.z();
  if (!in_visible_set(s.sensor, z0))
    s.fail("initial.p", s.find("initial.p"),
           "the start (with initial.alpha = " + std::to_string(z0[2]) + ") is " +
               why_not_visible(s.sensor, z0));
}

}  // namespace

void register_scene_keys(std::initializer_list<KeySpec> keys) {
  for (const KeySpec& k : keys) schema()[k.path] = k.type;
}

const toml::node* Scene::find(std::string_view key) const {
  return table.at_path(key).node();
}

void Scene::fail(std::string_view key, const toml::node* node, std::string_view why) const {
  std::string from;  // the --set that gave this key, if one did
  for (const std::string& ov : overrides)
    if (ov.size() > key.size() && ov.compare(0, key.size(), key) == 0 && ov[key.size()] == '=')
      from = ov;
  std::ostringstream os;
  if (!from.empty())
    os << "--set " << from << ": " << key;
  else if (node && node->source().begin.line > 0)
    os << source << ":" << node->source().begin.line << ": " << key;
  else
    os << source << ": " << key;
  if (node) os << " = " << show(*node);
  os << ": " << why;
  throw SceneError(os.str());
}

double Scene::number(std::string_view key, double def, double lo, double hi, bool lo_open,
                     bool hi_open) const {
  const toml::node* n = find(key);
  if (!n) return def;
  if (!n->is_number()) fail(key, n, "expected a number");
  const double v = n->value_or(0.0);
  if (!std::isfinite(v)) fail(key, n, "must be finite");
  const bool below = lo_open ? v <= lo : v < lo, above = hi_open ? v >= hi : v > hi;
  if (below || above) {
    std::ostringstream os;
    if (lo_open && lo == 0.0 && hi >= 1e300)
      os << "must be positive";
    else
      os << "must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    fail(key, n, os.str());
  }
  return v;
}

Scene parse_scene(std::string_view text, const std::string& source,
                  const std::vector<std::string>& overrides) {
  Scene s;
  s.source = source;
  s.overrides = overrides;
  try {
    s.table = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << source << ":" << e.source().begin.line << ":" << e.source().begin.column
       << ": TOML syntax error: " << e.description();
    throw SceneError(os.str());
  }
  for (const std::string& ov : overrides) apply_override(s.table, ov);
  check_keys(s, s.table, "");
  read(s);
  return s;
}

Scene load_scene_file(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot open the scene file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scene(text.str(), path, overrides);
}

Controller make_controller(const Scene& s) {
  return Controller(s.sensor, s.nf, s.controller, estimate_upsilon2(s.sensor, s.nf));
}

}  // namespace panservo
