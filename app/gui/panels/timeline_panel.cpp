// The timeline section (a back-end with a Timeline, e.g. a replay): scrub the recording.
#include <imgui.h>

#include "panel.hpp"

namespace panservo::gui {

namespace {

class TimelinePanel : public Panel {
 public:
  void draw(PanelContext& c) override {
    const Timeline& tl = *c.now.caps.timeline;
    const double t0 = tl.start_time(), t1 = tl.end_time();
    double t = c.now.lanes[0].state.current.t;
    ImGui::SetNextItemWidth(-1);
    if (ImGui::SliderScalar("##timeline", ImGuiDataType_Double, &t, &t0, &t1, "t = %.2f s"))
      c.send(ask::Seek{t});
    ImGui::Text("replay of %s", tl.source().c_str());
  }
};

PANSERVO_PANEL(
    TimelinePanel, "timeline", Slot::section, 20,
    [](const Capabilities& k) { return k.timeline != nullptr; }, true);

}  // namespace

}  // namespace panservo::gui
