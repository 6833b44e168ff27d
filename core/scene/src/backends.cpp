#include "panservo/scene/backends.hpp"

#include <map>
#include <stdexcept>
#include <vector>

#include "panservo/core/plant.hpp"
#include "panservo/core/runner.hpp"
#include "panservo/scene/scene.hpp"

namespace panservo {

namespace {

std::map<std::string, BackendInfo, std::less<>>& registry() {
  static std::map<std::string, BackendInfo, std::less<>> r = {
      {"ideal",
       {"ideal", "the model of eqs. 1-4 integrated with RK4 at sim.dt",
        [](const Scene& s, std::string_view) {
          auto plant = std::make_unique<IdealPlant>(s.sensor, s.initial);
          plant->set_disturbance(s.ideal_disturbance, s.sim.seed);
          return BackendInstance{std::move(plant), s.sim.dt};
        },
        "core"}}};
  return r;
}

std::vector<BackendWrapper>& wrappers() {
  static std::vector<BackendWrapper> w;
  return w;
}

}  // namespace

BackendWrapperRegistrar::BackendWrapperRegistrar(BackendWrapper wrap) {
  wrappers().push_back(wrap);
}

BackendRegistrar::BackendRegistrar(std::string name, std::string help, BackendFactory make,
                                   std::string section, BackendKind kind) {
  registry()[name] = {name, std::move(help), make, std::move(section), kind};
}

const BackendInfo* find_backend(std::string_view name) {
  const auto it = registry().find(name);
  return it == registry().end() ? nullptr : &it->second;
}

std::string backend_names() {
  std::string out;
  for (const auto& [name, info] : registry()) out += (out.empty() ? "" : ", ") + name;
  return out;
}

BackendInstance make_backend(const Scene& scene, std::string_view spec) {
  if (spec.empty()) spec = scene.sim.plant;
  const auto colon = spec.find(':');
  const std::string_view name = spec.substr(0, colon);
  const std::string_view arg = colon == std::string_view::npos ? "" : spec.substr(colon + 1);
  const BackendInfo* info = find_backend(name);
  if (!info)
    throw std::runtime_error("unknown robot back-end '" + std::string(name) +
                             "'; known: " + backend_names());
  BackendInstance b = info->make(scene, arg);
  for (BackendWrapper wrap : wrappers()) b = wrap(scene, std::move(b));
  if (b.backend && b.backend->extra_count() > kMaxExtra)
    throw std::runtime_error("robot back-end '" + std::string(name) + "' adds " +
                             std::to_string(b.backend->extra_count()) +
                             " trace columns; a trace holds at most " + std::to_string(kMaxExtra) +
                             " (kMaxExtra, runner.hpp)");
  return b;
}

}  // namespace panservo
