// The predicted ("ghost") trajectory: the closed loop run ahead of the simulation with the
// scene's own back-end (Box2D with its limits, terrain and the scene's seed), or the ideal
// plant for a live robot or a recording.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gui_app.hpp"
#include "panservo/app/session.hpp"
#include "panservo/core/plant.hpp"
#include "panservo/scene/keys.hpp"
#include "panservo/scene/trace.hpp"
#include "scene_editor.hpp"

namespace panservo::gui {

namespace {

// Runs `runner` for the horizon, stopping where the prediction can say no more, and says why
// it stopped short (empty: it ran the whole horizon).
std::string run_ahead(Runner& run, double horizon, double t0, int* saturated_ticks) {
  const double dt = run.dt();
  const long n = std::lround(horizon / dt);
  const long window = std::max(1L, std::lround(1.0 / dt));  // the stall test's span: 1 s
  double phi_then = run.last().out.phi;
  char buf[160];
  std::string stall;
  for (long i = 0; i < n; ++i) {
    run.step();
    const Sample& s = run.last();
    if (run.backend().saturated()) ++*saturated_ticks;
    if (s.out.status != Status::ok) {
      std::snprintf(buf, sizeof buf, "stops at t = %.2f s: landmark lost (%s)", t0 + s.t,
                    to_string(s.out.status));
      return buf;
    }
    if (i > 0 && i % window == 0) {
      // Not converged and phi down by less than 1 % in a second: the robot stalls (the
      // orientation's saturation eps_angle of eq. 5 holds it, or a limit does). Said, and the
      // prediction goes on.
      if (stall.empty() && s.out.phi > 1e-3 && s.out.phi > 0.99 * phi_then) {
        std::snprintf(buf, sizeof buf, "stalls from t = %.2f s (phi %.3g): eps_angle or a limit",
                      t0 + s.t, s.out.phi);
        stall = buf;
      }
      phi_then = s.out.phi;
    }
  }
  return stall;
}

}  // namespace

// The closed loop run ahead with the current parameters, sampled like the scene's trace. On
// the ideal plant, while a slider or the goal is being dragged, it steps at 5 ms (a preview,
// about 2.5 times cheaper); once the drag ends it runs again at the scene's dt.
void GuiApp::predict(bool coarse) {
  for (LaneView& l : lanes_) predict_lane(l, coarse);
  ghost_dirty_ = false;
}

void GuiApp::predict_lane(LaneView& l, bool coarse) {
  const Scene& s = l.scene;
  BodyState start = s.initial;
  const bool from_now = settings_.ghost_from_now && l.state.current.t > 0;
  if (from_now) start = l.state.current.x;
  const double t0 = from_now ? l.state.current.t : 0.0;
  Prediction& g = l.ghost;
  g = Prediction{};
  if (!start.z().allFinite() || !in_visible_set(s.sensor, start.z())) {
    g.why = "no prediction: the start is outside the visible set";
    return;
  }
  CollectSink sink(g.samples);
  // A live robot or a recording has no model of its own: the ideal plant predicts for it.
  // While a drag goes on, the ideal plant previews (a Box2D run costs tens of ms a frame);
  // the scene's back-end predicts again when it ends.
  const bool own = opts_.robot.empty() && s.sim.plant != "ideal";
  g.plant = own && !coarse ? s.sim.plant : "ideal";
  if (own && !coarse) {
    Scene ps = s;
    ps.initial = start;
    // A camera in front of the plant (docs/vision.md) is not part of what is predicted: its
    // first frame comes only after its latency (the prediction would stop at t = 0 with the
    // landmark "lost"), and a real one reads a device or a recording. The plant measures.
    if (get_param(ps, keys::kSensorKind)) set_param_text(ps, keys::kSensorKind, "ideal");
    try {
      Session sess(ps, "", editor_->upsilon2());
      Runner& run = sess.runner();
      run.add_sink(&sink);
      g.why = run_ahead(run, settings_.ghost_horizon, t0, &g.saturated);
      run.finish();
      g.steps = run.stats().ticks;
    } catch (const std::exception& e) {
      g.why = std::string("no prediction: ") + e.what();
    }
  } else {
    g.coarse = coarse && (own || s.sim.dt < kCoarseDt);
    const double dt = g.coarse ? std::max(kCoarseDt, s.sim.dt) : s.sim.dt;
    Controller ctl(s.sensor, s.nf, s.controller, editor_->upsilon2());
    IdealPlant plant(s.sensor, start);
    const int stride = std::max(1, static_cast<int>(std::lround(s.sim.sample_every / dt)));
    Runner runner(plant, ctl, dt, stride);
    runner.add_sink(&sink);
    g.why = run_ahead(runner, settings_.ghost_horizon, t0, &g.saturated);
    runner.finish();
    g.steps = runner.stats().ticks;
  }
  if (from_now)
    for (Sample& q : g.samples) q.t += t0;
}

void GuiApp::dump_ghost(const std::string& path) {
  const Prediction& g = lanes_[0].ghost;
  if (ghost_dirty_ || g.coarse || g.samples.empty()) predict(false);
  IdealPlant columns(lanes_[0].scene.sensor);
  CsvTraceWriter csv(path, columns);
  // The columns of the ideal plant (a Box2D prediction's extras are not written).
  for (const Sample& q : g.samples) csv.on_sample(q);
  csv.flush();
}

}  // namespace panservo::gui
