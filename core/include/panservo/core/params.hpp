// The parameter table: every scene parameter once, with its type, range, default, unit,
// label and the equation it enters. The scene reader and writer, --set, the GUI's controls,
// the serial link's PARAMS and sweeps iterate it (docs/contributing.md, "Add a parameter").
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "panservo/core/controller.hpp"
#include "panservo/core/delay_queue.hpp"
#include "panservo/core/plant.hpp"

namespace panservo {

enum class ParamType : std::uint8_t {
  real,         // a finite number in range
  integer,      // a whole number in range
  choice,       // one of `choices` (stored as its index)
  text,         // a string read by its section (sim.plant)
  vec2,         // [x, y], read by its section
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

// A slider for a live real parameter.
struct SliderSpec {
  double lo = 0, hi = 0;  // lo == hi: no slider
  bool log = false;
};

struct ParamInfo {
  std::string_view key;  // dotted scene key, "controller.k0"
  ParamType type = ParamType::real;
  double def = 0;  // default (a choice: its index)
  ParamRange range = kAny;
  std::span<const std::string_view> choices = {};        // scene names, index order
  std::span<const std::string_view> choice_labels = {};  // the GUI's names (empty: choices)
  std::string_view unit = "";                            // "m", "rad", "s", "N", "" for none
  std::string_view label = "";                           // the GUI's label
  std::string_view equation = "";                        // where it enters: "eq. 7"
  std::string_view help = "";                            // one line for docs/scenes.md and tooltips
  unsigned flags = 0;
  SliderSpec slider = {};

  bool live() const { return flags & kLive; }
  bool scalar() const {
    return type == ParamType::real || type == ParamType::integer || type == ParamType::choice;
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

// A parameter of a typed configuration C: its description and how to read and write it.
// Non-scalar entries (vec2, polygon, table arrays) have no accessors; their section reads them.
template <class C>
struct Param {
  ParamInfo info;
  double (*get)(const C&) = nullptr;
  void (*set)(C&, double) = nullptr;
};

// The entry of `table` with this key, or null.
template <class C>
const Param<C>* find_entry(std::span<const Param<C>> table, std::string_view key) {
  for (const Param<C>& p : table)
    if (p.info.key == key) return &p;
  return nullptr;
}

// A live entry's value in `c`, or nullopt when `table` has no live entry of this key.
template <class C>
std::optional<double> live_value(std::span<const Param<C>> table, const C& c,
                                 std::string_view key) {
  const Param<C>* p = find_entry(table, key);
  if (!p || !p->info.live() || !p->get) return std::nullopt;
  return p->get(c);
}
// Sets a live entry in `c`; false when there is none of this key or v is outside its range.
template <class C>
bool set_live_value(std::span<const Param<C>> table, C& c, std::string_view key, double v) {
  const Param<C>* p = find_entry(table, key);
  if (!p || !p->info.live() || !p->set || !p->info.check(v).empty()) return false;
  p->set(c, v);
  return true;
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

// The parameters PARAMS carries (flag kWire), in table order: every one acts on
// SceneConfig::controller.
std::span<const Param<SceneConfig>* const> wire_params();

}  // namespace panservo
