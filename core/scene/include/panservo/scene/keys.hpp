// Keys the code names outside the table's own loops (a GUI combo, a --set the program adds, a
// refusal). Each names its section; check_named_keys(), run once at start-up and by the tests,
// finds every one in its section's table, so a renamed entry fails there and not as a null
// pointer later.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "panservo/core/params.hpp"

namespace panservo {

struct ParamKey {
  std::string_view section;  // the section whose table lists it ("core", "vision", ...)
  std::string_view key;
  constexpr operator std::string_view() const { return key; }  // NOLINT: a key is its name
  std::string str() const { return std::string(key); }
  friend constexpr bool operator==(const ParamKey& k, std::string_view s) { return k.key == s; }
};

namespace keys {
inline constexpr ParamKey kGoalP{"core", "goal.p"};
inline constexpr ParamKey kGoalAlpha{"core", "goal.alpha"};
inline constexpr ParamKey kNfKind{"core", "nf.kind"};
inline constexpr ParamKey kK0{"core", "controller.k0"};
inline constexpr ParamKey kK1{"core", "controller.k1"};
inline constexpr ParamKey kOrientation{"core", "controller.orientation"};
inline constexpr ParamKey kSimPlant{"core", "sim.plant"};
inline constexpr ParamKey kSimDt{"core", "sim.dt"};
inline constexpr ParamKey kSimDuration{"core", "sim.duration"};
inline constexpr ParamKey kSimSampleEvery{"core", "sim.sample_every"};
inline constexpr ParamKey kSimSeed{"core", "sim.seed"};
inline constexpr ParamKey kControlRate{"box2d", "controller.rate_hz"};
inline constexpr ParamKey kWatchdog{"link", "link.watchdog"};
inline constexpr ParamKey kSensorKind{"vision", "sensor.kind"};
inline constexpr ParamKey kVisionFamily{"vision", "vision.family"};
inline constexpr ParamKey kVisionDetector{"vision", "vision.detector"};
}  // namespace keys

// Every key above.
std::span<const ParamKey> named_keys();
// One line for each named key its section (when built in) does not list; empty when all resolve.
std::vector<std::string> check_named_keys();
// The entry of a named key; throws std::logic_error (not a null dereference) when its section
// is not built in or does not list it.
const ParamInfo& param_info(ParamKey k);
// "key=value" for a --set the program adds.
inline std::string assignment(ParamKey k, std::string_view value) {
  return k.str() + "=" + std::string(value);
}

}  // namespace panservo
