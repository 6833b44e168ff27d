#include "panservo/scene/keys.hpp"

#include <stdexcept>

#include "panservo/scene/section.hpp"

namespace panservo {

namespace {

constexpr ParamKey kNamed[] = {
    keys::kGoalP,       keys::kGoalAlpha,      keys::kNfKind,       keys::kK0,
    keys::kK1,          keys::kOrientation,    keys::kSimPlant,     keys::kSimDt,
    keys::kSimDuration, keys::kSimSampleEvery, keys::kSimSeed,      keys::kControlRate,
    keys::kWatchdog,    keys::kSensorKind,     keys::kVisionFamily, keys::kVisionDetector,
};

// The entry of k in its section, or null.
const ParamInfo* lookup(ParamKey k) {
  const auto p = find_param(k.key);
  return p && p->section->name() == k.section ? &p->info() : nullptr;
}

}  // namespace

std::span<const ParamKey> named_keys() {
  return kNamed;
}

std::vector<std::string> check_named_keys() {
  std::vector<std::string> problems;
  for (const ParamKey& k : kNamed)
    if (find_section(k.section) && !lookup(k))
      problems.push_back(k.str() + ": named by the code but not in the table of section " +
                         std::string(k.section));
  return problems;
}

const ParamInfo& param_info(ParamKey k) {
  if (const ParamInfo* p = lookup(k)) return *p;
  throw std::logic_error(k.str() + ": not in the table of section " + std::string(k.section) +
                         (find_section(k.section) ? "" : " (not built in)"));
}

}  // namespace panservo
