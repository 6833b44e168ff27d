#include "panservo/app/session.hpp"
#include "panservo/scene/keys.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "panservo/core/capabilities.hpp"

namespace panservo {

namespace {

int stride_of(const Scene& s, double control_dt) {
  const double n = s.sim.sample_every / control_dt;
  if (n > 1e9) s.fail(keys::kSimSampleEvery, "must be at most 1e9 controller periods");
  if (n < 1 - 1e-9 || std::abs(n - std::round(n)) > 1e-6) {
    std::ostringstream os;
    os << "must be a whole multiple of the controller period " << control_dt << " s";
    s.fail(keys::kSimSampleEvery, os.str());
  }
  return static_cast<int>(std::round(n));
}

// Control ticks in sim.duration; a recording ends where it ends, not at sim.duration.
std::int64_t ticks_for(const Scene& s, const BackendInstance& b) {
  double d = s.sim.duration;
  if (const Timeline* tl = b.backend->timeline())
    d = std::min(d, tl->end_time() - b.backend->time());
  return std::max<std::int64_t>(0, std::llround(d / b.control_dt));
}

}  // namespace

Session::Session(const Scene& scene, std::string_view backend_spec)
    : Session(scene, backend_spec, estimate_upsilon2(scene.sensor, scene.nf)) {}

Session::Session(const Scene& scene, std::string_view backend_spec, double upsilon2)
    : scene_(scene),
      backend_(make_backend(scene, backend_spec)),
      controller_(scene.sensor, scene.nf, scene.controller, upsilon2),
      ticks_(ticks_for(scene, backend_)),
      runner_(*backend_.backend, controller_, backend_.control_dt,
              stride_of(scene, backend_.control_dt)) {}

void Session::check_bounds(bool with_trace) const {
  const double ticks = scene_.sim.duration / control_dt();
  if (ticks > kMaxTicks) {
    std::ostringstream os;
    os << "is " << ticks << " control ticks of " << control_dt() << " s: at most " << kMaxTicks;
    scene_.fail(keys::kSimDuration, os.str());
  }
  if (const double rows = std::ceil(scene_.sim.duration / scene_.sim.sample_every);
      with_trace && rows > kMaxRows) {
    std::ostringstream os;
    os << "the trace would have " << rows << " rows: at most " << kMaxRows
       << " (raise sim.sample_every or shorten sim.duration)";
    scene_.fail(keys::kSimSampleEvery, os.str());
  }
}

void Session::run_to_end() {
  for (std::int64_t i = runner_.stats().ticks; i < ticks_; ++i) runner_.step();
  runner_.finish();
  backend().finish();
}

GoalError goal_error(const Scene& s, const BodyState& x) {
  const Vec3 z = x.z(), z0 = s.nf.z_goal;
  return {(z - z0).head<2>().norm(), std::abs(wrap_angle(z[2] - z0[2]))};
}

}  // namespace panservo
