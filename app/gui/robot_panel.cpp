// The live robot's panel (serial link: statistics, e-stop, which side is in control), the
// replay timeline, and recording the trace of lane 1.
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <cmath>
#include <ctime>

#include "gui_app.hpp"
#include "panservo/scene/trace.hpp"

#include "panservo/core/capabilities.hpp"

#if PANSERVO_HAVE_SERIAL
#include "panservo/serial/serial_backend.hpp"
#endif

namespace panservo::gui {

// Before the simulation thread starts: the lanes are still this thread's.
void GuiApp::find_robot() {
  link_ = nullptr;
  timeline_ = nullptr;
  sim_->run_sync([&](std::vector<Lane>& l) {
    RobotBackend* b = &l[0].session->backend();
    timeline_ = b->timeline();
#if PANSERVO_HAVE_SERIAL
    link_ = dynamic_cast<serial::SerialBackend*>(b);
#endif
  });
}

std::string GuiApp::robot_summary() const {
#if PANSERVO_HAVE_SERIAL
  if (link_) {
    const serial::LinkStats st = link_->stats();
    return std::string(" | ") + (st.side == serial::ControlSide::robot ? "robot" : "host") +
           " in control | link " + (st.link_up ? "up" : "lost");
  }
#endif
  return "";
}

void GuiApp::estop(bool engage) {
#if PANSERVO_HAVE_SERIAL
  if (link_) link_->request_estop(engage);  // any thread (serial_backend.hpp)
#endif
  estopped_ = engage;
  if (engage) sim_->paused = false;  // the link keeps running; the robot brakes
}

void GuiApp::push_gains_to_robot() {
#if PANSERVO_HAVE_SERIAL
  if (link_ && !link_->push_params(lanes_[0].scene.controller))
    refuse("Gains not sent to the robot: each must be finite and positive.");
#endif
}

void GuiApp::record_trace(bool on) {
  if (on == trace_recording_) return;
  trace_recording_ = on;
  if (on) {
    char name[64];
    const std::time_t t = std::time(nullptr);
    std::strftime(name, sizeof name, "panservo-trace-%Y%m%d-%H%M%S.csv", std::localtime(&t));
    trace_path_ = name;
  }
  const std::string path = trace_path_;
  std::string* error = &trace_error_;
  sim_->post([on, path, error](std::vector<Lane>& lanes) {
    Lane& l = lanes[0];
    Runner& r = l.session->runner();
    if (on) {
      try {
        l.recorder = std::make_unique<CsvTraceWriter>(path, l.session->backend());
        r.add_sink(l.recorder.get());
      } catch (const std::exception& e) {
        *error = e.what();
      }
    } else if (l.recorder) {
      r.remove_sink(l.recorder.get());
      l.recorder->flush();
      l.recorder.reset();
    }
  });
}

void GuiApp::robot_panel() {
  if (ImGui::IsKeyPressed(GLFW_KEY_E, false) && !ImGui::GetIO().WantTextInput) estop(!estopped_);
  const bool live = link_ != nullptr;
  if (!ImGui::CollapsingHeader(live ? "Robot link" : "Trace", ImGuiTreeNodeFlags_DefaultOpen))
    return;
  if (ImGui::Button(trace_recording_ ? "Stop recording the trace" : "Record the trace"))
    record_trace(!trace_recording_);
  if (trace_recording_) ImGui::TextWrapped("writing %s", trace_path_.c_str());
  if (!trace_error_.empty()) ImGui::TextColored({1, 0.4f, 0.3f, 1}, "%s", trace_error_.c_str());
  if (timeline_) {
    // The timeline: scrub through the recording in the same views.
    const double t0 = timeline_->start_time(), t1 = timeline_->end_time();
    double t = lanes_[0].state.current.t;
    ImGui::SetNextItemWidth(-1);
    if (ImGui::SliderScalar("##timeline", ImGuiDataType_Double, &t, &t0, &t1, "t = %.2f s"))
      scrub_to(t);
    ImGui::Text("replay of %s", timeline_->source().c_str());
  }
#if PANSERVO_HAVE_SERIAL
  if (!live) return;
  const serial::LinkStats st = link_->stats();
  ImGui::PushStyleColor(ImGuiCol_Button,
                        estopped_ ? ImVec4(0.2f, 0.5f, 0.2f, 1) : ImVec4(0.75f, 0.1f, 0.1f, 1));
  if (ImGui::Button(estopped_ ? "Release e-stop (E)" : "E-STOP (E)", {-1, 36})) estop(!estopped_);
  ImGui::PopStyleColor();
  ImGui::Text("%s in control", st.side == serial::ControlSide::robot ? "ROBOT (onboard)" : "host");
  if (st.link_up)
    ImGui::TextColored({0.3f, 0.8f, 0.3f, 1}, "link up");
  else
    ImGui::TextColored({1, 0.35f, 0.3f, 1}, "LINK LOST%s", st.port_open ? "" : " (port closed)");
  if (st.robot_estopped) ImGui::TextColored({1, 0.35f, 0.3f, 1}, "robot e-stop latched");
  if (st.robot_watchdog) ImGui::TextColored({1, 0.7f, 0.2f, 1}, "robot watchdog: braking");
  if (ImGui::BeginTable("link", 2, ImGuiTableFlags_SizingStretchProp)) {
    const auto row = readout_row;
    row("measurements", "%.0f /s", st.meas_rate_hz);
    row("commands", "%.0f /s", st.cmd_rate_hz);
    row("round trip", "%.2f ms", st.rtt_ms);
    row("latency p99", "%.0f us", st.cmd_latency_p99_us);
    row("since heartbeat", "%.3f s", st.heartbeat_age_s);
    row("CRC errors", "%.0f", static_cast<double>(st.crc_errors));
    row("dropped seq", "%.0f", static_cast<double>(st.dropped_seq));
    row("link lost", "%.0f times", static_cast<double>(st.link_lost));
    row("params acked", "%.0f", static_cast<double>(st.params_acked));
    if (st.side == serial::ControlSide::robot) {
      row("robot phi", "%.4f", st.robot_phi);
      row("robot eta", "%.4f", st.robot_eta);
    }
    ImGui::EndTable();
  }
  if (!st.event.empty()) ImGui::TextWrapped("last event: %s", st.event.c_str());
  if (!st.error.empty()) ImGui::TextColored({1, 0.4f, 0.3f, 1}, "%s", st.error.c_str());
#endif
}

void GuiApp::scrub_to(double t) {
  if (!timeline_) return;
  sim_->paused = true;  // scrubbing holds the replay where it was put
  // The recording's rows are read-only once loaded, so the UI may read them.
  LaneView& l = lanes_[0];
  l.snap.trace.clear();
  const std::size_t last = timeline_->index_at(t);
  for (std::size_t i = 0; i <= last && i < timeline_->rows(); ++i)
    l.snap.trace.push_back(timeline_->recorded(i));
  Timeline* rp = timeline_;
  sim_->post([rp, t](std::vector<Lane>& lanes) {
    rp->seek(t);
    lanes[0].pending.clear();
    ++lanes[0].generation;
  });
  scrubbed_ = true;
}

}  // namespace panservo::gui
