// The Controls window: transport, gains, NF, compared lanes, robot, prediction, readouts.
#include <GLFW/glfw3.h>  // key codes (Dear ImGui 1.86 indexes KeysDown by them)
#include <imgui.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <string_view>

#include "../scene_editor.hpp"
#include "panel.hpp"
#include "panservo/scene/keys.hpp"
#include "widgets.hpp"

namespace panservo::gui {

namespace {

class ControlsPanel : public Panel {
 public:
  void keys(PanelContext& c) override;
  void draw(PanelContext& c) override;

 private:
  static void transport(PanelContext& c);
  static void gains_and_nf(PanelContext& c);
  static void compared(PanelContext& c);
  static void robot(PanelContext& c);
  static void prediction(PanelContext& c);
  static void sections(PanelContext& c);
  static float label_width(const SessionState& now);
  static void readouts(PanelContext& c);
};

PANSERVO_PANEL(ControlsPanel, "controls", Slot::window, 30, nullptr, false);

void ControlsPanel::keys(PanelContext& c) {
  if (shortcut(GLFW_KEY_SPACE)) c.send(ask::Pause{!c.now.paused});
  if (shortcut(GLFW_KEY_S, true)) c.send(ask::Step{});
  if (shortcut(GLFW_KEY_R)) c.editor.reset();
}

// The capabilities' sections (trace, timeline, camera, live link), under one header.
void ControlsPanel::sections(PanelContext& c) {
  const bool open = ImGui::CollapsingHeader(c.now.caps.live_link ? "Robot link" : "Trace",
                                            ImGuiTreeNodeFlags_DefaultOpen);
  for (const PanelEntry* e : c.sections)
    if (open || !e->info->under_header) e->panel->draw(c);
}

// The labels' column: as wide as the widest label of the controls, at most 55 % of the window
// (then the longest are cut, and their tooltips name them).
float ControlsPanel::label_width(const SessionState& now) {
  float w = 0;
  const auto fit = [&](std::string_view label) {
    w = std::max(w, ImGui::CalcTextSize(label.data(), label.data() + label.size(), true).x);
  };
  for (const char* l : {"real-time factor", "goal p1 p2 alpha", "seed (restarts)", "horizon [s]"})
    fit(l);
  for (const Param<SceneConfig>& p : core_params())
    if (p.info.live()) fit(p.info.label);
  for (const auto& entry : now.lanes[0].state.params) fit(entry.first->label);
  return std::min(w + ImGui::GetStyle().ItemInnerSpacing.x + 4, ImGui::GetWindowWidth() * 0.55f);
}

void ControlsPanel::draw(PanelContext& c) {
  const SessionState& now = c.now;
  Columns& cols = c.cols;
  Settings& settings = c.settings;
  const ImGuiIO& io = ImGui::GetIO();
  const float top = ImGui::GetFrameHeight();
  const float status_h = c.status_h;
  ImGui::SetNextWindowPos({0, top}, ImGuiCond_Always);
  ImGui::SetNextWindowSize({cols.left, io.DisplaySize.y - top - status_h}, ImGuiCond_Always);
  ImGui::SetNextWindowSizeConstraints(
      {std::min(240.0f, cols.left), io.DisplaySize.y - top - status_h},
      {io.DisplaySize.x * 0.5f, io.DisplaySize.y - top - status_h});
  ImGui::Begin("Controls", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse);
  // A width the user dragged to is remembered; one the window squeezed is not.
  if (const float w = ImGui::GetWindowWidth(); w != cols.left && !cols.squeezed)
    settings.left_width = cols.left = w;
  ImGui::PushItemWidth(-label_width(now));
  transport(c);
  gains_and_nf(c);
  compared(c);
  robot(c);
  prediction(c);
  ImGui::PopItemWidth();
  sections(c);
  readouts(c);
  ImGui::End();
}

// A control's new value through the editor: applied (and traced), or refused once.
void apply(PanelContext& c, std::string_view key, double v, bool settled = true) {
  const std::string why = c.editor.set(key, v, settled);
  if (why.empty()) item_trace().value(key, v);
  c.log.refuse_if(why);
}

// Run or pause, step, reset (on one line while they fit, else on the next: a narrow window),
// and the real-time factor.
void ControlsPanel::transport(PanelContext& c) {
  const SessionState& now = c.now;
  if (ImGui::Button(now.paused ? "Run (Space)" : "Pause (Space)")) c.send(ask::Pause{!now.paused});
  item_trace().item("button", "run");
  same_line_if_fits("Step (S)");
  if (ImGui::Button("Step (S)")) c.send(ask::Step{});
  item_trace().item("button", "step");
  same_line_if_fits("Reset (R)");
  if (ImGui::Button("Reset (R)")) c.editor.reset();
  item_trace().item("button", "reset");
  double rtf = c.settings.rtf;
  if (slider("real-time factor", &rtf, 0.05, 20.0, true, "%.2fx")) c.send(ask::RealTime{rtf});
}

void ControlsPanel::gains_and_nf(PanelContext& c) {
  const Scene& s = c.now.lanes[0].scene;
  if (ImGui::CollapsingHeader("Gains", ImGuiTreeNodeFlags_DefaultOpen))
    for (const Param<SceneConfig>& p : core_params()) {
      if (!p.info.live() || p.info.group() != "controller") continue;
      double v = p.get(s);
      if (control(p.info, &v)) apply(c, p.info.key, v);
    }
  if (ImGui::CollapsingHeader("Navigation function", ImGuiTreeNodeFlags_DefaultOpen)) {
    // A drag of eps, k or the goal redraws coarse level sets until it settles.
    bool settled = false;
    for (const Param<SceneConfig>& p : core_params()) {
      if (!p.info.live() || p.info.group() != "nf") continue;
      const bool choice = p.info.type == ParamType::choice;
      double v = p.get(s);
      if (control(p.info, &v)) apply(c, p.info.key, v, choice);
      settled |= !choice && ImGui::IsItemDeactivatedAfterEdit();
    }
    const Vec3 z = s.nf.z_goal;
    double goal[3] = {z[0], z[1], z[2]};
    if (ImGui::DragScalarN("goal p1 p2 alpha", ImGuiDataType_Double, goal, 3, 0.005f))
      c.log.refuse_if(c.editor.set_goal({goal[0], goal[1], goal[2]}, false));
    settled |= ImGui::IsItemDeactivatedAfterEdit();
    if (settled) c.editor.settle_nf();
  }
}

// Each compared lane's own orientation and NF (comparison mode).
void ControlsPanel::compared(PanelContext& c) {
  const SessionState& now = c.now;
  if (now.lane_count() > 1 &&
      ImGui::CollapsingHeader("Compared configurations", ImGuiTreeNodeFlags_DefaultOpen)) {
    for (int i = 1; i < now.lane_count(); ++i) {
      ImGui::PushID(i);
      ImGui::Text("%d: %s", i + 1, now.lanes[i].label.c_str());
      const Scene& li = now.lanes[i].scene;
      const ParamInfo& po = param_info(keys::kOrientation);
      const ParamInfo& pk = param_info(keys::kNfKind);
      double o = *get_param(li, po.key), k = *get_param(li, pk.key);
      if (combo("orientation", po, &o, po.labels()))
        c.log.refuse_if(c.editor.set_lane(i, po.key, o));
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", tooltip(po).c_str());
      if (combo("NF", pk, &k, pk.labels())) c.log.refuse_if(c.editor.set_lane(i, pk.key, k));
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", tooltip(pk).c_str());
      ImGui::PopID();
    }
  }
}

void ControlsPanel::robot(PanelContext& c) {
  const SessionState& now = c.now;
  const LaneState& st = now.lanes[0].state;
  const bool simulated = now.simulated();
  if (ImGui::CollapsingHeader("Robot and terrain", ImGuiTreeNodeFlags_DefaultOpen)) {
    // The back-end's live parameters (their descriptions were read when the lanes were made).
    for (auto [p, value] : st.params) {
      double v = value;
      if (control(*p, &v)) apply(c, p->key, v);
    }
    // The seed of the random disturbance and noise: a new seed restarts the run (simulations
    // only: a robot or a recording has no seed).
    // Shown and edited whole (64 bits: a sweep's run seeds are up to 2^52), within the table's
    // range.
    std::uint64_t seed = now.base.sim.seed;
    const std::uint64_t step = 1;
    if (simulated)
      ImGui::InputScalar("seed (restarts)", ImGuiDataType_U64, &seed, &step, nullptr, "%llu");
    if (simulated && ImGui::IsItemDeactivatedAfterEdit() &&
        param_info(keys::kSimSeed).range.contains(static_cast<double>(seed))) {
      Scene b = c.editor.edited_base();
      b.sim.seed = seed;
      c.editor.restart(std::move(b), false);
    }
  }
}

void ControlsPanel::prediction(PanelContext& c) {
  const SessionState& now = c.now;
  Settings& settings = c.settings;
  if (ImGui::CollapsingHeader("Prediction", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (ImGui::Checkbox("show", &settings.ghost)) c.send(ask::Predict{});
    ImGui::SameLine();
    if (ImGui::Checkbox("from now", &settings.ghost_from_now)) c.send(ask::Predict{});
    if (slider("horizon [s]", &settings.ghost_horizon, 1, 60, false, "%.0f"))
      c.send(ask::Predict{});
    if (settings.ghost)
      for (int i = 0; i < now.lane_count(); ++i) {
        const Prediction& g = now.lanes[i].ghost;
        const std::string who = now.lane_count() > 1 ? std::to_string(i + 1) + ": " : "";
        if (g.samples.empty())
          ImGui::TextDisabled("%spredicting ...", who.c_str());
        else
          ImGui::TextDisabled("%s%s plant%s, %.1f s ahead", who.c_str(), g.plant.c_str(),
                              g.coarse ? " (preview while dragging)" : "",
                              g.samples.back().t - g.samples.front().t);
        if (g.steps > 0 && g.saturated > 0)
          ImGui::TextColored({1, 0.7f, 0.2f, 1}, "%spredicted: saturated %.1f %% of ticks",
                             who.c_str(), 100.0 * g.saturated / static_cast<double>(g.steps));
        if (!g.why.empty()) {
          ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 0.7f, 0.2f, 1));
          wrapped_text(who + "predicted: " + g.why);
          ImGui::PopStyleColor();
        }
      }
    ImGui::Checkbox("field arrows", &settings.field_arrows);
    ImGui::SameLine();
    ImGui::Checkbox("slice at camera alpha", &settings.slice_camera);
  }
}

void ControlsPanel::readouts(PanelContext& c) {
  if (!ImGui::CollapsingHeader("Readouts", ImGuiTreeNodeFlags_DefaultOpen)) return;
  const SessionState& now = c.now;
  const LaneState& st = now.lanes[0].state;
  const Sample& cur = st.current;
  const ControllerOutput& o = cur.out;
  const bool ok = o.status == Status::ok;
  if (ImGui::BeginTable("readouts", 2, ImGuiTableFlags_SizingStretchProp)) {
    const auto row = readout_row;
    row("sim time", "%.2f s", now.drawn_time(0));
    if (!now.deterministic && !now.lockstep) {
      row("real-time factor", "%.2fx", now.measured_rtf);
      row("frame rate", "%.0f fps", ImGui::GetIO().Framerate);
      row("frame time", "%.1f ms median", now.frame_ms);
    }
    if (ok) {
      row("phi", "%.4f", o.phi);
      row("eta", "%.4f", o.eta);
      row("|e|", "%.4f", o.e.norm());
      row("theta_r", "%.3f rad", o.theta_r);
    }
    row("v1", "%.3f m/s^2", o.cmd.v1);
    row("v3", "%.3f rad/s^2", o.cmd.v3);
    row("u2", "%.3f rad/s", o.cmd.u2);
    row("Upsilon2", "%.1f", now.upsilon2);
    ImGui::EndTable();
  }
  if (ok)
    ImGui::TextColored({0.3f, 0.8f, 0.3f, 1}, "landmark visible");
  else if (now.waiting_for_first_frame(0))
    ImGui::TextColored({1, 0.7f, 0.2f, 1}, "waiting for the first frame");
  else
    ImGui::TextColored({1, 0.35f, 0.3f, 1}, "LANDMARK LOST (%s): safe command",
                       to_string(o.status));
  if (st.stats.landmark_lost > 0) ImGui::Text("lost %d times this run", st.stats.landmark_lost);
  if (!st.saturated.empty())
    ImGui::TextColored({1, 0.7f, 0.2f, 1}, "command saturates: %s", st.saturated.c_str());
  // Per limit of the back-end: ticks of this run on which the command hit it, and their share.
  if (!st.sat_kinds.empty()) {
    std::int64_t any = 0;
    for (std::int64_t n : st.sat_ticks) any += n;
    if (any == 0) {
      ImGui::TextDisabled("no limit hit this run");
    } else if (ImGui::BeginTable("limits", 3, ImGuiTableFlags_SizingStretchProp)) {
      const double all = std::max<double>(1.0, static_cast<double>(st.stats.ticks));
      for (std::size_t k = 0; k < st.sat_kinds.size() && k < st.sat_ticks.size(); ++k) {
        if (st.sat_ticks[k] == 0) continue;
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextColored({1, 0.7f, 0.2f, 1}, "%s", st.sat_kinds[k].c_str());
        ImGui::TableNextColumn();
        ImGui::Text("%lld ticks", static_cast<long long>(st.sat_ticks[k]));
        ImGui::TableNextColumn();
        ImGui::Text("%.1f %%", 100.0 * static_cast<double>(st.sat_ticks[k]) / all);
      }
      ImGui::EndTable();
    }
  }
  // PAUSED, refusals and errors are in the status bar (status_panel.cpp), always in sight.
}

}  // namespace

}  // namespace panservo::gui
