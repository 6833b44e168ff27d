// The trace panel (every back-end): record lane 1's trace as CSV.
#include <imgui.h>

#include <ctime>

#include "../gui_app.hpp"

namespace panservo::gui {

void GuiApp::record_trace(bool on) {
  if (on == trace_recording_) return;
  trace_recording_ = on;
  if (on) {
    char name[64];
    const std::time_t t = std::time(nullptr);
    std::strftime(name, sizeof name, "panservo-trace-%Y%m%d-%H%M%S.csv", std::localtime(&t));
    trace_path_ = name;
  }
  sim_->send(req::RecordTrace{on ? trace_path_ : std::string(), trace_error_});
}

void GuiApp::trace_panel() {
  if (!ImGui::CollapsingHeader(link_ ? "Robot link" : "Trace", ImGuiTreeNodeFlags_DefaultOpen)) {
    panels_open_ = false;
    return;
  }
  panels_open_ = true;
  if (ImGui::Button(trace_recording_ ? "Stop recording the trace" : "Record the trace"))
    record_trace(!trace_recording_);
  if (trace_recording_) ImGui::TextWrapped("writing %s", trace_path_.c_str());
  if (const std::string e = trace_error_->get(); !e.empty())
    ImGui::TextColored({1, 0.4f, 0.3f, 1}, "%s", e.c_str());
}

}  // namespace panservo::gui
