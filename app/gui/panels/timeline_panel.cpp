// The timeline panel (a back-end with a Timeline, e.g. a replay): scrub the recording.
#include <imgui.h>

#include "../gui_app.hpp"
#include "panservo/core/capabilities.hpp"

namespace panservo::gui {

void GuiApp::timeline_panel() {
  if (!panels_open_) return;
  const double t0 = timeline_->start_time(), t1 = timeline_->end_time();
  double t = lanes_[0].state.current.t;
  ImGui::SetNextItemWidth(-1);
  if (ImGui::SliderScalar("##timeline", ImGuiDataType_Double, &t, &t0, &t1, "t = %.2f s"))
    scrub_to(t);
  ImGui::Text("replay of %s", timeline_->source().c_str());
}

void GuiApp::scrub_to(double t) {
  if (!timeline_) return;
  sim_->paused = true;  // scrubbing holds the replay where it was put
  // The simulation thread runs the controller over the recording up to t and publishes that
  // instant: the robot, readouts, plots and trajectory all come from it (SimThread, Seek).
  sim_->send(req::Seek{t});
}

}  // namespace panservo::gui
