// The predicted ("ghost") trajectory: the ideal closed loop run ahead of the simulation.
#include <algorithm>
#include <cmath>

#include "gui_app.hpp"
#include "panservo/core/plant.hpp"
#include "panservo/scene/trace.hpp"
#include "scene_editor.hpp"

namespace panservo::gui {

// The ideal closed loop run ahead with the current parameters, sampled like the scene's trace.
// While a slider or the goal is being dragged it steps at 5 ms (a preview, about 2.5 times
// cheaper); once the drag ends it runs again at the scene's dt.
void GuiApp::predict(bool coarse) {
  const LaneView& l = lanes_[0];
  const Scene& s = l.scene;
  BodyState start = s.initial;
  if (settings_.ghost_from_now && l.state.current.t > 0) start = l.state.current.x;
  ghost_samples_.clear();
  ghost_dirty_ = false;
  if (!in_visible_set(s.sensor, start.z())) return;
  ghost_coarse_ = coarse && s.sim.dt < kCoarseDt;
  const double dt = ghost_coarse_ ? kCoarseDt : s.sim.dt;
  Controller ctl(s.sensor, s.nf, s.controller, editor_->upsilon2());
  IdealPlant plant(s.sensor, start);
  const int stride = std::max(1, static_cast<int>(std::lround(s.sim.sample_every / dt)));
  Runner runner(plant, ctl, dt, stride);
  CollectSink sink(ghost_samples_);
  runner.add_sink(&sink);
  for (long i = 0, n = std::lround(settings_.ghost_horizon / dt); i < n; ++i) {
    runner.step();
    if (runner.last().out.status != Status::ok) break;
  }
  runner.finish();
}

void GuiApp::dump_ghost(const std::string& path) {
  if (ghost_dirty_ || ghost_coarse_ || ghost_samples_.empty()) predict(false);
  IdealPlant columns(lanes_[0].scene.sensor);
  CsvTraceWriter csv(path, columns);
  for (const Sample& g : ghost_samples_) csv.on_sample(g);
  csv.flush();
}

}  // namespace panservo::gui
