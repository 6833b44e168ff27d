// The parameter table: every scene parameter once, with its type, range, default, unit,
// label and the equation it enters. The scene reader and writer, --set, the GUI's controls,
// the serial link's PARAMS and sweeps iterate it (docs/contributing.md, "Add a parameter").
#pragma once

#include <cstdint>
#include <cstdlib>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "panservo/core/controller.hpp"
#include "panservo/core/delay_queue.hpp"
#include "panservo/core/plant.hpp"

namespace panservo {

enum class ParamType : std::uint8_t {
  real,         // a finite number in range
  integer,      // a whole number in range
  choice,       // one of `choices` (stored as its index)
  text,         // a string (sim.plant)
  vector,       // `size` reals [x, y, ...] (goal.p)
  polygon,      // [[x, y], ...], read by its section
  table_array,  // [[section]] entries; their keys are written "name[].key"
};

struct ParamRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  bool contains(double v) const;
  // Why v is not in the range, naming the side it is beyond: "must be positive",
  // "must be >= 1", "must be <= 1e+06", "must be finite".
  std::string describe(double v) const;
};
inline constexpr ParamRange kPositive{0.0, std::numeric_limits<double>::infinity(), true};
inline constexpr ParamRange kNonNegative{0.0};
inline constexpr ParamRange kAny{};

// Flags of a parameter.
inline constexpr unsigned kLive = 1;      // may change while a run goes (GUI control)
inline constexpr unsigned kWire = 2;      // carried by the serial link's PARAMS, in table order
inline constexpr unsigned kRequired = 4;  // no default: a scene must give it

// What a parameter's value changes (ParamInfo::affects): a cache of something computed from
// these keys on the values of every entry that affects it (cache_key), so an entry added with
// its flag invalidates the cache by being added.
inline constexpr unsigned kAffectsNf = 1;          // phi (eqs. 17, 18), its level sets, Upsilon2
inline constexpr unsigned kAffectsSensor = 2;      // the sensor map c (eq. 15), as kAffectsNf
inline constexpr unsigned kAffectsController = 4;  // the control law (eqs. 5-9)
inline constexpr unsigned kAffectsPlant = 8;       // the robot and its run
inline constexpr unsigned kAffectsCamera = 16;     // a camera's frames (Box2D's, the vision one's)

// A slider for a live real parameter.
struct SliderSpec {
  double lo = 0, hi = 0;  // lo == hi: no slider
  bool log = false;
};

struct ParamInfo {
  std::string_view key;  // dotted scene key, "controller.k0"
  ParamType type = ParamType::real;
  double def = 0;                  // default (a choice: its index)
  std::string_view def_text = "";  // a text's default
  std::uint8_t size = 0;           // a vector's number of reals
  ParamRange range = kAny;
  std::span<const std::string_view> choices = {};        // scene names, index order
  std::span<const std::string_view> choice_labels = {};  // the GUI's names (empty: choices)
  std::string_view unit = "";                            // "m", "rad", "s", "N", "" for none
  std::string_view label = "";                           // the GUI's label
  std::string_view equation = "";                        // where it enters: "eq. 7"
  std::string_view help = "";                            // one line for docs/scenes.md and tooltips
  unsigned affects = 0;                                  // what its value changes: kAffectsNf, ...
  unsigned flags = 0;
  SliderSpec slider = {};

  bool live() const { return flags & kLive; }
  // An entry of each element of a table array ("terrain.patch[].friction"), read by its section.
  bool indexed() const { return key.find("[]") != std::string_view::npos; }
  // One number at one key (a real, an integer or a choice, not in a table array): what
  // get_param, set_param, sweeps and the GUI's controls take.
  bool scalar() const {
    return !indexed() &&
           (type == ParamType::real || type == ParamType::integer || type == ParamType::choice);
  }
  // The GUI's names of the choices (the scene's when the entry has none of its own).
  std::span<const std::string_view> labels() const {
    return choice_labels.empty() ? choices : choice_labels;
  }
  // The key's first part, its TOML table ("controller"), and the rest ("k0").
  std::string_view group() const { return key.substr(0, key.find('.')); }
  std::string_view name() const { return key.substr(key.find('.') + 1); }
  // A choice's index by name; -1 when unknown.
  int choice_index(std::string_view name) const;
  // Whether v can be this parameter's value (check() without the message: no allocation).
  bool accepts(double v) const;
  // Why v cannot be this parameter's value, or empty when it can.
  std::string check(double v) const;
};

// How an entry of a typed configuration C is read and written: one pair of functions for its
// kind (the others null). Entries read by their section (polygons, table arrays and their
// indexed keys) have none.
template <class C>
struct ParamAccess {
  double (*get)(const C&) = nullptr;  // real, integer, choice (its index)
  void (*set)(C&, double) = nullptr;
  std::string_view (*get_text)(const C&) = nullptr;  // text
  void (*set_text)(C&, std::string_view) = nullptr;
  void (*get_vector)(const C&, double* out) = nullptr;  // vector: ParamInfo::size reals
  void (*set_vector)(C&, const double* v) = nullptr;
};

namespace detail {

template <class T>
inline constexpr bool kIsTuple = false;
template <class... T>
inline constexpr bool kIsTuple<std::tuple<T...>> = true;

// A number or an enum as the table's double, and back (a choice's index, a whole number).
template <class T>
constexpr double to_number(const T& v) {
  if constexpr (std::is_enum_v<T>)
    return static_cast<double>(static_cast<std::underlying_type_t<T>>(v));
  else
    return static_cast<double>(v);
}
template <class T>
constexpr T from_number(double v) {
  if constexpr (std::is_enum_v<T>)
    return static_cast<T>(static_cast<std::underlying_type_t<T>>(v));
  else
    return static_cast<T>(v);
}

}  // namespace detail

// The accessors of one field, from `F`: a captureless lambda taking the configuration (const
// or not) and returning a reference to the field, in the field's own type (a double, an
// integer, an enum, a std::string), or a std::tie of the n doubles of a vector entry. It
// converts to the ParamAccess of any C the lambda accepts; PANSERVO_FIELD writes it.
template <class F>
struct FieldRef {
  template <class C>
  constexpr operator ParamAccess<C>() const {  // NOLINT: the table's entries convert
    using R = std::remove_cvref_t<decltype(F{}(std::declval<C&>()))>;
    ParamAccess<C> a;
    if constexpr (detail::kIsTuple<R>) {
      a.get_vector = [](const C& c, double* out) {
        std::apply([&](const auto&... x) { ((*out++ = x), ...); }, F{}(c));
      };
      a.set_vector = [](C& c, const double* v) {
        std::apply([&](auto&... x) { ((x = *v++), ...); }, F{}(c));
      };
    } else if constexpr (std::is_same_v<R, std::string>) {
      a.get_text = [](const C& c) -> std::string_view { return F{}(c); };
#ifndef PANSERVO_NO_HEAP  // the microcontroller sets no text (cmake/toolchains/cortex-m7.cmake)
      a.set_text = [](C& c, std::string_view v) { F{}(c) = std::string(v); };
#endif
    } else {
      static_assert(std::is_arithmetic_v<R> || std::is_enum_v<R>,
                    "a table entry is a number, an enum, a std::string or a std::tie of doubles");
      a.get = [](const C& c) -> double { return detail::to_number(F{}(c)); };
      a.set = [](C& c, double v) { F{}(c) = detail::from_number<R>(v); };
    }
    return a;
  }
};
template <class F>
constexpr FieldRef<F> field(F) {
  return {};
}

// The accessors of the field at `path` of the entry's configuration: PANSERVO_FIELD(nf.eps),
// PANSERVO_FIELD(robot.gait.kind) (an enum). Every section's table uses it.
#define PANSERVO_FIELD(path) ::panservo::field([](auto& c_) -> auto& { return c_.path; })

// A parameter of a typed configuration C: its description and how to read and write it.
template <class C>
struct Param {
  ParamInfo info;
  ParamAccess<C> access = {};

  // A scalar entry's value as the table's number (a choice: its index), and back.
  double get(const C& c) const { return access.get(c); }
  void set(C& c, double v) const { access.set(c, v); }
};

// The entry of `table` with this key, or null.
template <class C>
const Param<C>* find_entry(std::span<const Param<C>> table, std::string_view key) {
  for (const Param<C>& p : table)
    if (p.info.key == key) return &p;
  return nullptr;
}
// The entry of `table` with this key, which the table must have (a key the code names: a
// missing one is a bug, refused here rather than dereferenced as null; the tests look each up).
template <class C>
const Param<C>& entry(std::span<const Param<C>> table, std::string_view key) {
  if (const Param<C>* p = find_entry(table, key)) return *p;
#if defined(__cpp_exceptions)
  throw std::logic_error("no parameter " + std::string(key) + " in the table");
#else
  std::abort();  // a build without exceptions (the robot's microcontroller)
#endif
}

// A live entry's value in `c`, or nullopt when `table` has no live entry of this key.
template <class C>
std::optional<double> live_value(std::span<const Param<C>> table, const C& c,
                                 std::string_view key) {
  const Param<C>* p = find_entry(table, key);
  if (!p || !p->info.live() || !p->access.get) return std::nullopt;
  return p->access.get(c);
}
// Sets a live entry in `c`; false when there is none of this key or v is outside its range.
template <class C>
bool set_live_value(std::span<const Param<C>> table, C& c, std::string_view key, double v) {
  const Param<C>* p = find_entry(table, key);
  if (!p || !p->info.live() || !p->access.set || !p->info.check(v).empty()) return false;
  p->access.set(c, v);
  return true;
}

// The values of the entries of `table` that affect any of `what` (kAffectsNf, ...), in table
// order, vectors as their reals: the identity of a cache computed from them.
template <class C>
std::vector<double> cache_key(std::span<const Param<C>> table, const C& c, unsigned what) {
  std::vector<double> key;
  for (const Param<C>& p : table) {
    if (!(p.info.affects & what)) continue;
    if (p.access.get) key.push_back(p.access.get(c));
    if (p.access.get_vector) {
      key.resize(key.size() + p.info.size);
      p.access.get_vector(c, key.data() + key.size() - p.info.size);
    }
  }
  return key;
}

struct SimSettings {
  std::string plant = "ideal";
  double dt = 0.002;           // integration step of the ideal plant [s]
  double duration = 20.0;      // [s]
  double sample_every = 0.01;  // trace row period [s]
  std::uint64_t seed = 0;      // random disturbances and sensor noise
};

// What the core sections of a scene describe ([beacon], [camera], [goal], [nf], [controller],
// [initial], [sim]; docs/scenes.md).
struct SceneConfig {
  double half_spacing = 1.0;  // h
  double half_fov_deg = 45.0;
  SensorModel sensor;  // from half_spacing and half_fov_deg (update_sensor)
  NfParams nf;
  ControllerConfig controller;
  BodyState initial;
  SimSettings sim;
  FrameTiming frames;                  // sensor.camera_hz, sensor.latency (Box2D's and vision's)
  PlantDisturbance ideal_disturbance;  // the ideal plant's (disturbance.fore, ...)

  void update_sensor() { sensor = SensorModel::from_degrees(half_spacing, half_fov_deg); }
};

// The core's parameters, in the order docs/scenes.md and the GUI show them.
std::span<const Param<SceneConfig>> core_params();
const Param<SceneConfig>* find_core_param(std::string_view key);
// A core entry the code names (panservo/scene/keys.hpp): never null (throws std::logic_error for a
// key not in the table, which the tests check for every one).
const Param<SceneConfig>& core_param(std::string_view key);

// The identity of what phi is computed from (the entries with kAffectsNf, which all live in
// SceneConfig::nf), for a cache that holds an NfParams rather than a scene (the level sets).
std::vector<double> nf_cache_key(const NfParams& nf);

// The parameters PARAMS carries (flag kWire), in table order: every one acts on
// SceneConfig::controller.
std::span<const Param<SceneConfig>* const> wire_params();

}  // namespace panservo
