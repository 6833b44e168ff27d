// Robot back-ends found by name at run time. Each plugin fills the registry with a static
// BackendRegistrar; scenes and the CLI pick one with a string ("ideal", "box2d",
// "serial:/dev/ttyUSB0@115200").
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "panservo/core/backend.hpp"

namespace panservo {

struct Scene;

struct BackendInstance {
  std::unique_ptr<RobotBackend> backend;
  double control_dt = 0;  // controller period for this back-end [s]
};

// Makes a back-end for a scene; `arg` is what followed "name:" in the spec (may be empty).
using BackendFactory = BackendInstance (*)(const Scene& scene, std::string_view arg);

// What stands behind a back-end: a simulation (it can be run anywhere, e.g. by emulate), a
// real robot, or a recording.
enum class BackendKind : std::uint8_t { simulation, robot, recording };

struct BackendInfo {
  std::string name, help;
  BackendFactory make;
  std::string section;  // the scene section (section.hpp) whose live parameters it takes
  BackendKind kind = BackendKind::simulation;
};

struct BackendRegistrar {
  BackendRegistrar(std::string name, std::string help, BackendFactory make,
                   std::string section = {}, BackendKind kind = BackendKind::simulation);
};

// Wraps every back-end make_backend makes, in registration order (a camera in front of the
// plant's sensor, plugins/vision): returns `inner` itself when the scene does not ask for it.
using BackendWrapper = BackendInstance (*)(const Scene& scene, BackendInstance inner);
struct BackendWrapperRegistrar {
  explicit BackendWrapperRegistrar(BackendWrapper wrap);
};

const BackendInfo* find_backend(std::string_view name);
// "box2d, ideal" for messages.
std::string backend_names();
// Makes the back-end `spec` names, or the scene's sim.plant when spec is empty. Throws
// std::runtime_error naming the spec when it is unknown.
BackendInstance make_backend(const Scene& scene, std::string_view spec = {});

}  // namespace panservo
