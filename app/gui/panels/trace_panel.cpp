// The trace section (every back-end): record lane 1's trace as CSV.
#include <imgui.h>

#include "panel.hpp"
#include "widgets.hpp"

namespace panservo::gui {

namespace {

class TracePanel : public Panel {
 public:
  void draw(PanelContext& c) override {
    const SessionState& now = c.now;
    if (ImGui::Button(now.trace_recording ? "Stop recording the trace" : "Record the trace"))
      c.send(ask::RecordTrace{!now.trace_recording});
    if (now.trace_recording) wrapped_text("writing " + now.trace_path);
    if (!now.trace_error.empty())
      ImGui::TextColored({1, 0.4f, 0.3f, 1}, "%s", now.trace_error.c_str());
  }
};

PANSERVO_PANEL(TracePanel, "trace", Slot::section, 10, nullptr, true);

}  // namespace

}  // namespace panservo::gui
