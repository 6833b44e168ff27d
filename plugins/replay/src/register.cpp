// Registers the "replay" back-end.
#include <stdexcept>

#include "panservo/replay/replay_backend.hpp"
#include "panservo/scene/backends.hpp"
#include "panservo/scene/scene.hpp"
#include "panservo/scene/trace.hpp"

namespace panservo {

namespace {

BackendInstance make_replay(const Scene& scene, std::string_view arg) {
  if (arg.empty()) throw TraceError("the replay back-end needs a trace: replay:FILE.csv");
  auto r = std::make_unique<ReplayBackend>(std::string(arg), scene.sensor, scene.sim.duration);
  const double period = r->control_period(scene.sim.sample_every);
  return {std::move(r), period};
}

const BackendRegistrar replay_registrar(
    "replay",
    "plays back a trace CSV (docs/link.md): replay:FILE.csv; the controller runs again on "
    "the recorded measurements",
    make_replay, {}, BackendKind::recording);

}  // namespace

}  // namespace panservo
