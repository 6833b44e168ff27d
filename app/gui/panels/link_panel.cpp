// The live link panel (a back-end with a LiveLink: the serial robot): statistics, e-stop,
// which side is in control; gains go to the robot as PARAMS.
#include <GLFW/glfw3.h>
#include <imgui.h>

#include "panel.hpp"
#include "widgets.hpp"

namespace panservo::gui {

namespace {

class LinkPanel : public Panel {
 public:
  void keys(PanelContext& c) override {
    if (shortcut(GLFW_KEY_E)) estop(c, !estopped_);
  }
  void draw(PanelContext& c) override;
  std::string summary() const override { return estopped_ ? " | e-stop engaged" : ""; }

 private:
  void estop(PanelContext& c, bool engage) {
    c.now.caps.live_link->request_estop(engage);  // any thread (capabilities.hpp)
    estopped_ = engage;
    if (engage) c.send(ask::Pause{false});  // the link keeps running; the robot brakes
  }
  bool estopped_ = false;
};

PANSERVO_PANEL(
    LinkPanel, "live link", Slot::section, 40,
    [](const Capabilities& k) { return k.live_link != nullptr; }, true);

void LinkPanel::draw(PanelContext& c) {
  const LinkStats& st = c.now.link;
  ImGui::PushStyleColor(ImGuiCol_Button,
                        estopped_ ? ImVec4(0.2f, 0.5f, 0.2f, 1) : ImVec4(0.75f, 0.1f, 0.1f, 1));
  if (ImGui::Button(estopped_ ? "Release e-stop (E)" : "E-STOP (E)", {-1, 36}))
    estop(c, !estopped_);
  ImGui::PopStyleColor();
  ImGui::Text("%s in control", st.side == ControlSide::robot ? "ROBOT (onboard)" : "host");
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
    // -1 means none yet: said so, not shown as a time.
    const auto maybe = [&](const char* name, const char* fmt, double v) {
      if (v >= 0)
        row(name, fmt, v);
      else
        readout_text(name, "none yet");
    };
    maybe("round trip", "%.2f ms", st.rtt_ms);
    maybe("latency p99", "%.0f us", st.cmd_timed > 0 ? st.cmd_latency_p99_us : -1);
    maybe("since heartbeat", "%.3f s", st.heartbeat_age_s);
    row("CRC errors", "%.0f", static_cast<double>(st.crc_errors));
    row("dropped seq", "%.0f", static_cast<double>(st.dropped_seq));
    row("link lost", "%.0f times", static_cast<double>(st.link_lost));
    row("params acked", "%.0f", static_cast<double>(st.params_acked));
    if (st.side == ControlSide::robot) {
      row("robot phi", "%.4f", st.robot_phi);
      row("robot eta", "%.4f", st.robot_eta);
    }
    ImGui::EndTable();
  }
  if (!st.event.empty()) wrapped_text("last event: " + st.event);
  if (!st.error.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 0.4f, 0.3f, 1));
    wrapped_text(st.error);  // wrapped: a port error is long
    ImGui::PopStyleColor();
  }
  if (!st.link_up)
    ImGui::TextWrapped(
        "No robot is drawn while there is no link; the port is tried again in "
        "the background.");
}

}  // namespace

}  // namespace panservo::gui
