#include "panservo/scene/scene.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <utility>

#include "document.hpp"
#include "panservo/scene/backends.hpp"
#include "panservo/scene/section.hpp"

namespace panservo {

namespace {

// ---- the schema: every key of every section ----

const char* type_name(ParamType t) {
  switch (t) {
    case ParamType::real:
      return "a number";
    case ParamType::integer:
      return "an integer";
    case ParamType::choice:
    case ParamType::text:
      return "a string";
    case ParamType::vector:
    case ParamType::polygon:
      return "an array";
    case ParamType::table_array:
      return "an array of tables";
  }
  return "?";
}

bool has_type(const toml::node& n, ParamType t) {
  switch (t) {
    case ParamType::real:
      return n.is_number();
    case ParamType::integer:
      return n.is_integer();
    case ParamType::choice:
    case ParamType::text:
      return n.is_string();
    case ParamType::vector:
    case ParamType::polygon:
      return n.is_array();
    case ParamType::table_array:
      return n.is_array_of_tables();
  }
  return false;
}

const ParamInfo* schema_entry(std::string_view key) {
  for (const auto& s : sections())
    for (const ParamInfo* p : s->params())
      if (p->key == key) return p;
  return nullptr;
}

// Refuses, before the TOML parser sees it, a line longer than kMaxSceneLine or a dotted key of
// more than kMaxKeyParts parts: the parser recurses on each part (and check_keys on each
// table), so a key of 50,000 parts would overflow the stack. `where` names the text in the
// message ("file.toml", or "--set KEY=VALUE" with no line number). Strings and
// comments are skipped, so a dot inside a value's string does not count.
void check_bounds(std::string_view text, const std::string& where, bool with_line = true) {
  const auto refuse = [&](std::size_t line, const std::string& why) {
    throw SceneError(with_line ? where + ":" + std::to_string(line) + ": " + why
                               : where + ": " + why);
  };
  std::size_t line = 1, line_start = 0;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i < text.size() && text[i] != '\n') continue;
    if (i - line_start > kMaxSceneLine)
      refuse(line, "a line of " + std::to_string(i - line_start) + " characters (at most " +
                       std::to_string(kMaxSceneLine) +
                       "): " + truncated(text.substr(line_start, i - line_start)));
    ++line;
    line_start = i + 1;
  }
  // A run of bare-key characters, quoted strings, blanks and dots: a key (or a number).
  const auto bare = [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == ' ' || c == '\t';
  };
  line = 1;
  std::size_t run_start = std::string_view::npos, run_line = 1, parts = 1;
  const auto end_run = [&] {
    run_start = std::string_view::npos;
    parts = 1;
  };
  const auto in_run = [&](std::size_t at) {
    if (run_start == std::string_view::npos) {
      run_start = at;
      run_line = line;
    }
  };
  std::size_t i = 0;
  // Skips a string opened at i by `q` (one quote, or three for a multi-line one).
  const auto skip_string = [&](char q) {
    const bool multi = text.substr(i, 3) == std::string(3, q);
    i += multi ? 3 : 1;
    for (; i < text.size(); ++i) {
      const char c = text[i];
      if (c == '\n') {
        if (!multi) return;  // unterminated: the parser says so
        ++line;
      } else if (c == '\\' && q == '"') {
        if (i + 1 < text.size() && text[i + 1] == '\n') ++line;
        ++i;
      } else if (c == q && (!multi || text.substr(i, 3) == std::string(3, q))) {
        i += multi ? 3 : 1;
        return;
      }
    }
  };
  while (i < text.size()) {
    const char c = text[i];
    if (c == '"' || c == '\'') {
      in_run(i);
      skip_string(c);
      continue;
    }
    if (c == '.') {
      in_run(i);
      if (++parts > kMaxKeyParts)
        refuse(run_line, "key " + truncated(text.substr(run_start, i - run_start)) +
                             " has more than " + std::to_string(kMaxKeyParts) + " dotted parts");
    } else if (bare(c)) {
      if (c != ' ' && c != '\t') in_run(i);
    } else {
      end_run();
      if (c == '#')
        while (i < text.size() && text[i] != '\n') ++i;
      if (i < text.size() && text[i] == '\n') ++line;
    }
    ++i;
  }
}

// Keys that were renamed: the new name, for a message that says what to write.
constexpr std::pair<std::string_view, std::string_view> kRenamed[] = {
    {"vision.camera_hz", "sensor.camera_hz"},
    {"vision.latency", "sensor.latency"},
};
constexpr double kMaxDelayedFrames = 1e6;

// Refuses any key the table does not list, or a value of the wrong type; and tables nested
// deeper than kMaxKeyParts (inline tables can nest a dotted key in another's value). `prefix`
// is the schema's form of the path ("terrain.slab[]"), `shown` the document's
// ("terrain.slab[2]"), which the refusals name.
void check_keys(const Scene& s, const toml::table& t, const std::string& prefix,
                const std::string& shown, std::size_t depth = 1) {
  for (const auto& [k, node] : t) {
    const std::string name(k.str());
    const std::string path = prefix.empty() ? name : prefix + "." + name;
    const std::string at = shown.empty() ? name : shown + "." + name;
    if (depth > kMaxKeyParts)
      throw SceneError(s.source + ": key " + truncated(at) + " is nested deeper than " +
                       std::to_string(kMaxKeyParts) + " tables");
    if (const ParamInfo* p = schema_entry(path)) {
      if (!has_type(node, p->type)) s.fail(at, std::string("expected ") + type_name(p->type));
      if (p->type == ParamType::table_array) {
        std::size_t i = 0;
        for (const auto& e : *node.as_array())
          check_keys(s, *e.as_table(), path + "[]", at + "[" + std::to_string(i++) + "]",
                     depth + 1);
      }
      continue;
    }
    if (const toml::table* sub = node.as_table()) {
      check_keys(s, *sub, path, at, depth + 1);
      continue;
    }
    for (const auto& [from, to] : kRenamed)
      if (path == from)
        s.fail(at, "renamed " + std::string(to) + " (one pair of keys for every camera)");
    s.fail(at, "unknown key (see docs/scenes.md)");
  }
}

// Applies "key=value": value is TOML (1.5, "kr", [0, -2]) or else taken as a bare string.
void apply_override(toml::table& root, const std::string& ov) {
  const auto eq = ov.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError("--set " + ov + ": expected key=value, e.g. --set controller.k0=4");
  const std::string key = ov.substr(0, eq), text = ov.substr(eq + 1);
  const std::string where = "--set " + truncated(ov);
  if (ov.size() > kMaxSceneLine)
    throw SceneError(where + ": " + std::to_string(ov.size()) + " characters (at most " +
                     std::to_string(kMaxSceneLine) + ")");
  if (const auto parts = std::count(key.begin(), key.end(), '.') + 1;
      static_cast<std::size_t>(parts) > kMaxKeyParts)
    throw SceneError(where + ": the key has " + std::to_string(parts) + " dotted parts (at most " +
                     std::to_string(kMaxKeyParts) + ")");
  check_bounds("v = " + text, where, false);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    parsed.insert("v", text);
  }
  // A text key takes what follows '=' as its text: sensor.source=0 is the device "0".
  if (const ParamInfo* p = schema_entry(key);
      p && p->type == ParamType::text && !parsed.get("v")->is_string())
    parsed.insert_or_assign("v", text);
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

// Sets a dotted key of a TOML table, making tables on the way.
void set_path(toml::table& root, std::string_view key, toml::node&& value) {
  toml::table* t = &root;
  for (auto dot = key.find('.'); dot != std::string_view::npos; dot = key.find('.')) {
    const std::string part(key.substr(0, dot));
    key.remove_prefix(dot + 1);
    toml::node* n = t->get(part);
    if (!n || !n->is_table()) n = &t->insert_or_assign(part, toml::table{}).first->second;
    t = n->as_table();
  }
  value.visit([&](auto&& v) { t->insert_or_assign(std::string(key), std::move(v)); });
}

// ---- the core sections ----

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

void read_core(const SceneReader& r, SceneConfig& c) {
  c.update_sensor();
  // A plant may carry an argument: "serial:/dev/ttyUSB0@115200", "replay:run.csv".
  if (!find_backend(c.sim.plant.substr(0, c.sim.plant.find(':'))))
    r.fail("sim.plant", "unknown plant; known: " + backend_names());
  // The goal and the start depend on several keys: a --set of one of them is what to blame.
  const auto blamed = [&](std::initializer_list<std::string_view> keys) {
    std::string_view key = *keys.begin();
    for (const std::string& ov : r.scene().overrides)
      for (const std::string_view k : keys)
        if (ov.size() > k.size() && ov.compare(0, k.size(), k) == 0 && ov[k.size()] == '=') key = k;
    return key;
  };
  if (!in_visible_set(c.sensor, c.nf.z_goal))
    r.fail(blamed({"goal.p", "goal.alpha", "beacon.half_spacing", "camera.half_fov_deg"}),
           "the goal is " + why_not_visible(c.sensor, c.nf.z_goal));
  const Vec3 z0 = c.initial.z();
  if (!in_visible_set(c.sensor, z0))
    r.fail(blamed({"initial.p", "initial.alpha", "beacon.half_spacing", "camera.half_fov_deg"}),
           "the start (with initial.alpha = " + std::to_string(z0[2]) + ") is " +
               why_not_visible(c.sensor, z0));
  // A camera's delay line holds latency * rate frames.
  if (c.frames.latency * c.frames.rate_hz > kMaxDelayedFrames)
    r.fail("sensor.latency", "sensor.latency * sensor.camera_hz must be at most 1e6 frames");
}

SceneConfig& core_slot(Scene& s) {
  return s;
}

}  // namespace

// Defined in terrain.cpp.
const SectionSpec<Terrain>& terrain_section();

// ---- the section registry ----

namespace {

std::vector<std::unique_ptr<Section>>& registry() {
  static std::vector<std::unique_ptr<Section>> r = [] {
    std::vector<std::unique_ptr<Section>> v;
    v.push_back(std::make_unique<detail::TypedSection<SceneConfig>>(SectionSpec<SceneConfig>{
        "core", "The controller, its model and the run", core_params(), &read_core, &core_slot}));
    v.push_back(std::make_unique<detail::TypedSection<Terrain>>(terrain_section()));
    return v;
  }();
  return r;
}

}  // namespace

void register_section(std::unique_ptr<Section> section) {
  auto& r = registry();
  // The built-in sections first, then the others by name: one order whatever the link order.
  const auto at = std::find_if(r.begin() + 2, r.end(),
                               [&](const auto& s) { return s->name() > section->name(); });
  r.insert(at, std::move(section));
}

std::span<const std::unique_ptr<Section>> sections() {
  return registry();
}

const Section* find_section(std::string_view name) {
  for (const auto& s : registry())
    if (s->name() == name) return s.get();
  return nullptr;
}

std::optional<ParamRef> find_param(std::string_view key) {
  for (const auto& s : registry()) {
    const auto ps = s->params();
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (ps[i]->key == key) return ParamRef{s.get(), i};
  }
  return std::nullopt;
}

std::vector<ParamRef> all_params() {
  std::vector<ParamRef> out;
  for (const auto& s : registry())
    for (std::size_t i = 0; i < s->params().size(); ++i) out.push_back({s.get(), i});
  return out;
}

// ---- documents ----

const toml::node* find_node(const Scene& s, std::string_view key) {
  return s.document ? s.document->table.at_path(key).node() : nullptr;
}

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

void Scene::fail(std::string_view key, std::string_view why) const {
  fail_at(*this, key, find_node(*this, key), why);
}

void fail_at(const Scene& s, std::string_view key, const toml::node* node, std::string_view why) {
  const std::vector<std::string>& overrides = s.overrides;
  const std::string& source = s.source;
  std::string from;  // the --set that gave this key, if one did
  for (const std::string& ov : overrides)
    if (ov.size() > key.size() && ov.compare(0, key.size(), key) == 0 && ov[key.size()] == '=')
      from = ov;
  std::ostringstream os;
  if (!from.empty())
    os << "--set " << truncated(from) << ": " << truncated(key);
  else if (node && node->source().begin.line > 0)
    os << source << ":" << node->source().begin.line << ": " << truncated(key);
  else
    os << source << ": " << truncated(key);
  if (node) os << " = " << show(*node);
  os << ": " << why;
  throw SceneError(os.str());
}

// ---- the reader ----

bool SceneReader::has(std::string_view key) const {
  return find_node(scene_, key) != nullptr;
}

std::size_t SceneReader::count(std::string_view key) const {
  const toml::node* n = find_node(scene_, key);
  return n && n->is_array() ? n->as_array()->size() : 0;
}

double SceneReader::number(std::string_view key, const ParamInfo& info) const {
  const toml::node* n = find_node(scene_, key);
  if (!n) {
    if (info.flags & kRequired) fail(key, "missing required key");
    return info.def;
  }
  double v = 0;
  if (info.type == ParamType::choice) {
    const int i = info.choice_index(n->value_or(std::string()));
    v = i < 0 ? -1.0 : i;
  } else {
    if (!n->is_number()) fail(key, "expected a number");
    v = n->value_or(0.0);
  }
  if (const std::string why = info.check(v); !why.empty()) fail(key, why);
  return v;
}

std::vector<double> SceneReader::vector(std::string_view key, const ParamInfo& info) const {
  const toml::node* n = find_node(scene_, key);
  std::vector<double> v(info.size, 0.0);
  if (!n) {
    if (info.flags & kRequired) fail(key, "missing required key");
    return v;
  }
  const toml::array* a = n->as_array();
  bool numbers = a && a->size() == v.size();
  for (std::size_t i = 0; numbers && i < v.size(); ++i) numbers = (*a)[i].is_number();
  if (!numbers)
    fail(key, "expected an array of " + std::to_string(v.size()) + " numbers" +
                  (v.size() == 2 ? " [x, y]" : ""));
  for (std::size_t i = 0; i < v.size(); ++i) {
    v[i] = (*a)[i].value_or(0.0);
    if (!std::isfinite(v[i])) fail(key, "must be finite");
  }
  return v;
}

std::string SceneReader::text(std::string_view key, std::string_view def) const {
  const toml::node* n = find_node(scene_, key);
  return n ? n->value_or(std::string()) : std::string(def);
}

// ---- reading and writing ----

Scene parse_scene(std::string_view text, const std::string& source,
                  const std::vector<std::string>& overrides) {
  Scene s;
  s.source = source;
  s.overrides = overrides;
  check_bounds(text, source);
  auto doc = std::make_shared<SceneDocument>();
  try {
    doc->table = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << source << ":" << e.source().begin.line << ":" << e.source().begin.column
       << ": TOML syntax error: " << e.description();
    throw SceneError(os.str());
  }
  for (const std::string& ov : overrides) apply_override(doc->table, ov);
  s.document = std::move(doc);
  check_keys(s, s.document->table, "", "");
  for (const auto& section : sections()) section->read(s);
  return s;
}

Scene load_scene_file(const std::string& path, const std::vector<std::string>& overrides) {
  // Bounded in size and time: /dev/zero or a pipe that never ends is not read forever.
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!ec && (fs::is_directory(st) || fs::is_character_file(st) || fs::is_block_file(st) ||
              fs::is_socket(st)))
    throw SceneError(path + ": not a scene file (a folder or a device)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot open the scene file");
  std::string text;
  char chunk[65536];
  const auto t0 = std::chrono::steady_clock::now();
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxSceneBytes)
      throw SceneError(path + ": more than " + std::to_string(kMaxSceneBytes >> 20) +
                       " MiB: not a scene file");
    if (std::chrono::steady_clock::now() - t0 > kMaxSceneRead)
      throw SceneError(path + ": still reading after " + std::to_string(kMaxSceneRead.count()) +
                       " s: not a scene file");
  }
  if (in.bad()) throw SceneError(path + ": cannot read the scene file");
  return parse_scene(text, path, overrides);
}

std::string truncated(std::string_view text, std::size_t n) {
  return text.size() <= n ? std::string(text) : std::string(text.substr(0, n)) + "...";
}

namespace {

// The scene as TOML with every number in toml++'s 17 digits (what scene_hash hashes).
std::string full_text(const Scene& s) {
  toml::table t = s.document ? s.document->table : toml::table{};
  for (const ParamRef& p : all_params()) {
    const ParamInfo& info = p.info();
    if (info.indexed() || !p.section->bound(p.index)) continue;
    const bool given = find_node(s, info.key) || (info.flags & kRequired);
    switch (info.type) {
      case ParamType::text: {
        // As the document gave it (a section may resolve a path it names), else when set.
        const std::string v = p.section->get_text(s, p.index);
        if (!find_node(s, info.key) && v != info.def_text)
          set_path(t, info.key, toml::value<std::string>(v));
        break;
      }
      case ParamType::vector: {
        const std::vector<double> v = p.section->get_vector(s, p.index);
        if (!given && std::all_of(v.begin(), v.end(), [](double x) { return x == 0; })) break;
        toml::array a;
        for (const double x : v) a.push_back(x);
        set_path(t, info.key, std::move(a));
        break;
      }
      default: {
        const double v = p.section->get(s, p.index);
        if (v == info.def && !given) break;
        if (info.type == ParamType::choice)
          set_path(
              t, info.key,
              toml::value<std::string>(std::string(info.choices[static_cast<std::size_t>(v)])));
        else if (info.type == ParamType::integer)
          set_path(t, info.key, toml::value<std::int64_t>(static_cast<std::int64_t>(v)));
        else
          set_path(t, info.key, toml::value<double>(v));
      }
    }
  }
  std::ostringstream os;
  os << t << "\n";
  return os.str();
}

// `text` with each float outside strings and comments in the shortest form that reads back
// exactly (std::to_chars): 0.03, not 0.029999999999999999; a float stays a float (30.0).
std::string shortest_floats(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  const auto number_char = [](char c) {
    return std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == 'e' || c == 'E' ||
           c == '+' || c == '-' || c == '_';
  };
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
    if (c == '"' || c == '\'') {  // a string, to its closing quote
      std::size_t j = i + 1;
      while (j < text.size() && text[j] != c) j += text[j] == '\\' && c == '"' ? 2 : 1;
      j = std::min(j + 1, text.size());
      out.append(text, i, j - i);
      i = j;
      continue;
    }
    if (c == '#') {  // a comment, to the end of its line
      const std::size_t j = std::min(text.find('\n', i), text.size());
      out.append(text, i, j - i);
      i = j;
      continue;
    }
    const bool starts = std::isdigit(static_cast<unsigned char>(c)) ||
                        ((c == '-' || c == '+') && i + 1 < text.size() &&
                         std::isdigit(static_cast<unsigned char>(text[i + 1])));
    const bool in_word = i > 0 && (std::isalnum(static_cast<unsigned char>(text[i - 1])) ||
                                   text[i - 1] == '_' || text[i - 1] == '.');
    if (!starts || in_word) {
      out += c;
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < text.size() && number_char(text[j])) ++j;
    const std::string token = text.substr(i, j - i);
    double v = 0;
    const bool is_float =
        token.find_first_of(".eE") != std::string::npos && token.find('_') == std::string::npos;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
    if (is_float && ec == std::errc() && end == token.data() + token.size()) {
      char buf[32];
      const auto r = std::to_chars(buf, buf + sizeof buf, v);
      std::string shortest(buf, r.ptr);
      if (shortest.find_first_of(".en") == std::string::npos) shortest += ".0";
      out += shortest;
    } else {
      out += token;
    }
    i = j;
  }
  return out;
}

}  // namespace

std::uint64_t scene_hash(const Scene& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (const char ch : full_text(s)) h = (h ^ static_cast<unsigned char>(ch)) * 1099511628211ull;
  return h;
}

std::string write_scene(const Scene& s) {
  return shortest_floats(full_text(s));
}

std::string scene_identity(const Scene& s) {
  return full_text(s);
}

std::optional<double> get_param(const Scene& s, std::string_view key) {
  const auto p = find_param(key);
  if (!p || !p->info().scalar()) return std::nullopt;
  return p->section->get(s, p->index);
}

std::string set_param(Scene& s, std::string_view key, double value) {
  const auto p = find_param(key);
  if (!p || !p->info().scalar())
    return std::string(key) + ": not a scalar parameter (see panservo params)";
  if (std::string why = p->info().check(value); !why.empty()) return why;
  if (!s.sections.count(std::string(p->section->name())) && p->section->name() != "core" &&
      p->section->name() != "terrain")
    return std::string(key) + ": the scene has no " + std::string(p->section->name()) + " section";
  p->section->set(s, p->index, value);
  s.update_sensor();
  return {};
}

std::optional<std::vector<double>> get_param_vector(const Scene& s, std::string_view key) {
  const auto p = find_param(key);
  if (!p || p->info().type != ParamType::vector || !p->section->bound(p->index))
    return std::nullopt;
  return p->section->get_vector(s, p->index);
}

std::optional<std::string> get_param_string(const Scene& s, std::string_view key) {
  const auto p = find_param(key);
  if (!p || p->info().type != ParamType::text || !p->section->bound(p->index)) return std::nullopt;
  return p->section->get_text(s, p->index);
}

std::string set_param_text(Scene& s, std::string_view key, std::string_view value) {
  const auto p = find_param(key);
  if (!p) return truncated(key) + ": unknown key (see docs/scenes.md)";
  const ParamInfo& info = p->info();
  double v = 0;
  if (info.type == ParamType::choice) {
    const int i = info.choice_index(value);
    if (i < 0) return info.check(-1);
    v = i;
  } else {
    const std::string text(value);
    char* end = nullptr;
    v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size())
      return std::string(key) + " = " + text + ": expected a number";
  }
  return set_param(s, key, v);
}

Controller make_controller(const Scene& s) {
  return Controller(s.sensor, s.nf, s.controller, estimate_upsilon2(s.sensor, s.nf));
}

}  // namespace panservo
