#include "gui_app.hpp"

#include <GLFW/glfw3.h>  // key codes (Dear ImGui 1.86 indexes KeysDown by them)
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "panels/panels.hpp"
#include "panservo/core/plant.hpp"
#include "panservo/scene/section.hpp"
#include "panservo/scene/trace.hpp"
#include "scene_editor.hpp"

namespace panservo::gui {

namespace {

constexpr std::size_t kMaxTrace = 20000;  // samples kept per lane for the views

std::string_view name_of(NfKind k) {
  return find_core_param("nf.kind")->info.choices[static_cast<std::size_t>(k)];
}
std::string_view name_of(Orientation o) {
  return find_core_param("controller.orientation")->info.choices[static_cast<std::size_t>(o)];
}

// Lane i of the comparison (the paper's Fig. 2): the scene, KR instead of the new NF, and
// the non-smooth orientation controller.
Scene lane_scene(const Scene& base, int i, std::string* label) {
  Scene s = base;
  if (i == 1) {
    s.nf.kind = base.nf.kind == NfKind::kr ? NfKind::eq18 : NfKind::kr;
    *label = "NF " + std::string(name_of(s.nf.kind));
  } else if (i == 2) {
    s.controller.orientation = base.controller.orientation == Orientation::smooth
                                   ? Orientation::nonsmooth
                                   : Orientation::smooth;
    *label = std::string(name_of(s.controller.orientation)) + " orientation";
  } else {
    *label = "NF " + std::string(name_of(s.nf.kind)) + ", " +
             std::string(name_of(s.controller.orientation));
  }
  return s;
}

bool slider(const char* label, double* v, double lo, double hi, bool log,
            const char* fmt = "%.4g") {
  return ImGui::SliderScalar(label, ImGuiDataType_Double, v, &lo, &hi, fmt,
                             log ? ImGuiSliderFlags_Logarithmic : 0);
}

// A choice of the parameter table, by its labels.
bool combo(const char* label, const ParamInfo& p, double* v,
           std::span<const std::string_view> labels) {
  bool changed = false;
  const std::size_t now = static_cast<std::size_t>(*v);
  if (ImGui::BeginCombo(label, std::string(labels[now]).c_str())) {
    for (std::size_t i = 0; i < p.choices.size(); ++i)
      if (ImGui::Selectable(std::string(labels[i]).c_str(), i == now)) {
        *v = static_cast<double>(i);
        changed = true;
      }
    ImGui::EndCombo();
  }
  return changed;
}
bool combo(const ParamInfo& p, double* v) {
  return combo(std::string(p.label).c_str(), p, v,
               p.choice_labels.empty() ? p.choices : p.choice_labels);
}

// The control of a live table entry: a slider or a combo. Returns true when it changed *v.
bool control(const ParamInfo& p, double* v) {
  const bool changed = p.type == ParamType::choice ? combo(p, v)
                                                   : slider(std::string(p.label).c_str(), v,
                                                            p.slider.lo, p.slider.hi, p.slider.log);
  if (ImGui::IsItemHovered() && !p.help.empty())
    ImGui::SetTooltip("%s: %s%s%s", std::string(p.key).c_str(), std::string(p.help).c_str(),
                      p.equation.empty() ? "" : ", ", std::string(p.equation).c_str());
  return changed;
}

Vec2 to_vec(const ImVec2& v) {
  return {v.x, v.y};
}

}  // namespace

void readout_row(const char* name, const char* fmt, double v) {
  ImGui::TableNextRow();
  ImGui::TableNextColumn();
  ImGui::TextUnformatted(name);
  ImGui::TableNextColumn();
  ImGui::Text(fmt, v);
}

GuiApp::GuiApp(const Scene& scene, const GuiOptions& opts, Settings& settings)
    : base_(scene), opts_(opts), settings_(settings) {
  renderer_ = std::make_unique<render::Renderer>();
  rebuild_sim();
}

GuiApp::~GuiApp() = default;

void GuiApp::rebuild_sim() {
  const int n = settings_.compare ? settings_.compare_lanes : 1;
  std::vector<LaneView> lanes(n);
  std::vector<Scene> scenes;
  for (int i = 0; i < n; ++i) {
    lanes[i].scene = lane_scene(base_, i, &lanes[i].label);
    // Keep the user's view when the lanes are rebuilt.
    if (i < static_cast<int>(lanes_.size()) && lanes_[i].view_set) {
      lanes[i].view = lanes_[i].view;
      lanes[i].view_set = true;
    }
    scenes.push_back(lanes[i].scene);
  }
  sim_.reset();
  sim_ = std::make_unique<SimThread>(scenes, opts_.robot);
  sim_->rtf = settings_.rtf;
  double upsilon2 = 0;
  // The thread has not started: its lanes are still ours to read.
  sim_->run_sync([&](std::vector<Lane>& l) {
    for (int i = 0; i < n; ++i)
      lanes[i].snap =
          render::snapshot_of(lanes[i].scene, l[i].session->backend(), l[i].session->controller());
    upsilon2 = l[0].session->controller().upsilon2();
  });
  lanes_ = std::move(lanes);
  editor_ = std::make_unique<SceneEditor>(
      lanes_, *sim_, upsilon2,
      SceneEditor::Hooks{[this] { push_gains_to_robot(); }, [this] { ghost_dirty_ = true; }});
  trace_recording_ = false;
  find_robot();
  if (!opts_.lockstep) sim_->start();
  ghost_dirty_ = true;
}

bool GuiApp::open_scene(const std::string& path) {
  try {
    Scene s = load_scene_file(path);
    base_ = std::move(s);
    opts_.scene_path = path;
    settings_.add_recent(path);
    rebuild_sim();
    message_.clear();
    return true;
  } catch (const std::exception& e) {
    refuse(std::string("Could not open the scene; keeping the current one.\n") + e.what());
    return false;
  }
}

void GuiApp::refuse(const std::string& why) {
  message_ = why;
  message_time_ = ImGui::GetTime();
}

// Pulls the newest samples of every lane into its snapshot.
void GuiApp::pull() {
  for (int i = 0; i < lanes(); ++i) {
    LaneView& l = lanes_[i];
    const int gen = l.state.generation;
    sim_->drain(i, l.state);
    if (gen != l.state.generation && !(i == 0 && std::exchange(scrubbed_, false)))
      l.snap.trace.clear();
    l.snap.trace.insert(l.snap.trace.end(), l.state.fresh.begin(), l.state.fresh.end());
    l.state.fresh.clear();
    if (l.snap.trace.size() > kMaxTrace + 2000)
      l.snap.trace.erase(l.snap.trace.begin(), l.snap.trace.end() - kMaxTrace);
    l.snap.current = l.state.current;
    l.snap.slab_poses = l.state.slab_poses;
    l.snap.nf = l.scene.nf;
    l.snap.controller = l.scene.controller;
  }
}

void GuiApp::drop_files(const std::vector<std::string>& paths) {
  dropped_.insert(dropped_.end(), paths.begin(), paths.end());
}

void GuiApp::set_compare(bool on) {
  if (settings_.compare == on) return;
  settings_.compare = on;
  sync_base();
  rebuild_sim();
}

// The first lane's edited parameters become the scene the lanes are rebuilt from.
void GuiApp::sync_base() {
  const Scene& s = lanes_[0].scene;
  base_.nf = s.nf;
  base_.controller = s.controller;
  base_.initial = s.initial;
}

void GuiApp::toggle_pause() {
  sim_->paused = !sim_->paused;
}
void GuiApp::request_step() {
  sim_->paused = true;
  ++sim_->step_requests;
}

void GuiApp::reset() {
  editor_->reset();
}

// Before the simulation thread starts: the lanes are still this thread's.
void GuiApp::find_robot() {
  panels_.clear();
  sim_->run_sync([&](std::vector<Lane>& l) {
    RobotBackend& b = l[0].session->backend();
    link_ = b.live_link();
    timeline_ = b.timeline();
    for (const CapabilityPanel& p : capability_panels())
      if (p.applies(b)) panels_.push_back(&p);
  });
}

void GuiApp::capability_panels_ui() {
  for (const CapabilityPanel* p : panels_) (this->*(p->draw))();
}

void GuiApp::refuse_if(const std::string& why) {
  if (!why.empty()) refuse(why);
}

bool GuiApp::set_param(const std::string& key, double v) {
  if (!std::isfinite(v)) {
    refuse(key + " = " + std::to_string(v) + ": must be finite");
    return false;
  }
  if (key == "goal.p1" || key == "goal.p2" || key == "goal.alpha") {
    Vec3 z = lanes_[0].scene.nf.z_goal;
    z[key == "goal.p1" ? 0 : key == "goal.p2" ? 1 : 2] = v;
    const std::string why = editor_->set_goal(z, true);
    refuse_if(why);
    return why.empty();
  }
  if (key == "rtf") {
    settings_.rtf = std::clamp(v, 0.01, 100.0);
    sim_->rtf = settings_.rtf;
    return true;
  }
  const std::string why = editor_->set(key, v);
  refuse_if(why);
  return why.empty();
}

namespace {

class Collect final : public SampleSink {
 public:
  explicit Collect(std::vector<Sample>& v) : v_(v) {}
  void on_sample(const Sample& s) override { v_.push_back(s); }

 private:
  std::vector<Sample>& v_;
};

}  // namespace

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
  Collect sink(ghost_samples_);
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

void GuiApp::frame_time(double ms) {
  frame_ms_.push_back(ms);
}

double GuiApp::frame_time_median(bool whole_run) const {
  if (frame_ms_.empty()) return 0;
  const std::size_t n = whole_run ? frame_ms_.size() : std::min<std::size_t>(120, frame_ms_.size());
  std::vector<double> v(frame_ms_.end() - n, frame_ms_.end());
  std::nth_element(v.begin(), v.begin() + n / 2, v.end());
  return v[n / 2];
}

std::string GuiApp::summary() {
  // Read back from the simulation thread: what the simulation actually used.
  Gains g;
  Vec3 goal;
  BodyState x, x0;
  double t = 0;
  std::string backend;
  sim_->run_sync([&](std::vector<Lane>& l) {
    g = l[0].session->controller().config().gains;
    goal = l[0].session->controller().nf().z_goal;
    x = l[0].session->backend().state();
    x0 = l[0].scene.initial;
    t = l[0].session->backend().time();
    backend = l[0].session->backend().name();
  });
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "gui: %ld frames | sim t %.3f s | robot moved %.4f m from its start | goal "
                "(%.4f, %.4f, %.4f) | start (%.4f, %.4f, %.4f) | k0 %g k1 %g eps_angle %g | "
                "ghost %zu points | frame time median %.1f ms",
                frames_, t, std::hypot(x.p1 - x0.p1, x.p2 - x0.p2), goal[0], goal[1], goal[2],
                x0.p1, x0.p2, x0.theta, g.k0, g.k1, g.eps_angle, ghost_samples_.size(),
                frame_time_median(true));
  std::string out = buf;
  out += " | lanes " + std::to_string(lanes()) + " | backend " + backend;
  out += robot_summary();
  if (estopped_) out += " | e-stop engaged";
  if (!message_.empty()) {
    std::string m = message_;
    std::replace(m.begin(), m.end(), '\n', ' ');
    out += " | message: " + m;
  }
  return out;
}

void GuiApp::build(float fb_scale) {
  fb_scale_ = fb_scale;
  ++frames_;
  for (const std::string& path : std::exchange(dropped_, {})) open_scene(path);
  pull();
  const ImGuiIO& io = ImGui::GetIO();

  if (!io.WantTextInput) {
    if (ImGui::IsKeyPressed(GLFW_KEY_SPACE, false)) toggle_pause();
    if (ImGui::IsKeyPressed(GLFW_KEY_S, true)) request_step();
    if (ImGui::IsKeyPressed(GLFW_KEY_R, false)) reset();
    if (ImGui::IsKeyPressed(GLFW_KEY_F, false))
      for (LaneView& l : lanes_) l.view_set = false;
  }
  if (ImGui::IsKeyPressed(GLFW_KEY_F12, false)) screenshot_ = true;

  menu_bar();
  controls_panel();
  task_views(io);
  image_panel();
  plots_panel();
  file_popups();

  interactive_ = dragging_ == 1 || ImGui::IsAnyItemActive();
  if (settings_.ghost &&
      (ghost_dirty_ || settings_.ghost_from_now || (ghost_coarse_ && !interactive_)))
    predict(interactive_);
  if (!settings_.ghost) ghost_samples_.clear();
}

void GuiApp::menu_bar() {
  if (!ImGui::BeginMainMenuBar()) return;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("Open scene...", "Ctrl+O")) open_popup_ = true;
    if (ImGui::BeginMenu("Open recent", !settings_.recent.empty())) {
      for (const std::string& r : std::vector<std::string>(settings_.recent))
        if (ImGui::MenuItem(r.c_str())) open_scene(r);
      ImGui::EndMenu();
    }
    if (ImGui::MenuItem("Save scene as...", "Ctrl+S")) {
      save_path_ = opts_.scene_path.empty() ? "scene.toml" : opts_.scene_path;
      save_popup_ = true;
    }
    ImGui::Separator();
    if (ImGui::MenuItem("Screenshot", "F12")) screenshot_ = true;
    if (ImGui::MenuItem("Record video frames", nullptr, recording_)) set_recording(!recording_);
    if (ImGui::MenuItem("Record the trace (CSV)", nullptr, trace_recording_))
      record_trace(!trace_recording_);
    ImGui::Separator();
    if (ImGui::MenuItem("Quit", "Ctrl+Q")) quit_ = true;
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    ImGui::MenuItem("Reference field arrows", nullptr, &settings_.field_arrows);
    ImGui::MenuItem("Slice at the camera's alpha", nullptr, &settings_.slice_camera);
    if (ImGui::MenuItem("Predicted trajectory", nullptr, &settings_.ghost)) ghost_dirty_ = true;
    if (ImGui::MenuItem("Predict from now", nullptr, &settings_.ghost_from_now))
      ghost_dirty_ = true;
    if (ImGui::MenuItem("Reset task view", "F"))
      for (LaneView& l : lanes_) l.view_set = false;
    ImGui::Separator();
    if (ImGui::MenuItem("Comparison mode (Fig. 2)", nullptr, settings_.compare))
      set_compare(!settings_.compare);
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Help")) {
    ImGui::TextUnformatted(
        "Space pause/run, S single step, R reset, F reset view, F12 screenshot,\n"
        "E e-stop (live robot)\n"
        "Task view: drag to pan, wheel to zoom, double-click to reset the view.\n"
        "Drag the goal marker to move the goal. Paused: drag the robot to set the start,\n"
        "Shift+drag to turn it. Running: drag the robot to shove it.");
    ImGui::EndMenu();
  }
  ImGui::EndMainMenuBar();
  const bool ctrl = ImGui::GetIO().KeyCtrl;
  if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_O, false)) open_popup_ = true;
  if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_S, false)) {
    save_path_ = opts_.scene_path.empty() ? "scene.toml" : opts_.scene_path;
    save_popup_ = true;
  }
  if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_Q, false)) quit_ = true;
}

void GuiApp::file_popups() {
  if (open_popup_) ImGui::OpenPopup("Open scene");
  if (save_popup_) ImGui::OpenPopup("Save scene");
  open_popup_ = save_popup_ = false;
  if (ImGui::BeginPopupModal("Open scene", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::SetNextItemWidth(420);
    const bool enter = ImGui::InputText("file", &open_path_, ImGuiInputTextFlags_EnterReturnsTrue);
    for (const std::string& r : settings_.recent)
      if (ImGui::Selectable(r.c_str())) open_path_ = r;
    if (ImGui::Button("Open") || enter) {
      open_scene(open_path_);
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
  if (ImGui::BeginPopupModal("Save scene", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::SetNextItemWidth(420);
    const bool enter = ImGui::InputText("file", &save_path_, ImGuiInputTextFlags_EnterReturnsTrue);
    if (ImGui::Button("Save") || enter) {
      std::ofstream out(save_path_);
      out << "# Saved by panservo gui (docs/scenes.md)\n" << write_scene(lanes_[0].scene);
      if (!out) {
        refuse("Could not write " + save_path_);
      } else {
        opts_.scene_path = save_path_;
        settings_.add_recent(save_path_);
      }
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
}

void GuiApp::controls_panel() {
  const ImGuiIO& io = ImGui::GetIO();
  const float top = ImGui::GetFrameHeight();
  ImGui::SetNextWindowPos({0, top}, ImGuiCond_Always);
  ImGui::SetNextWindowSize({settings_.left_width, io.DisplaySize.y - top}, ImGuiCond_Always);
  ImGui::SetNextWindowSizeConstraints({240, io.DisplaySize.y - top},
                                      {io.DisplaySize.x * 0.5f, io.DisplaySize.y - top});
  ImGui::Begin("Controls", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse);
  settings_.left_width = ImGui::GetWindowWidth();
  ImGui::PushItemWidth(-110);

  // Transport.
  if (ImGui::Button(sim_->paused ? "Run (Space)" : "Pause (Space)")) toggle_pause();
  ImGui::SameLine();
  if (ImGui::Button("Step (S)")) request_step();
  ImGui::SameLine();
  if (ImGui::Button("Reset (R)")) reset();
  double rtf = settings_.rtf;
  if (slider("real-time factor", &rtf, 0.05, 20.0, true, "%.2fx")) set_param("rtf", rtf);

  Scene& s = lanes_[0].scene;
  if (ImGui::CollapsingHeader("Gains", ImGuiTreeNodeFlags_DefaultOpen))
    for (const Param<SceneConfig>& p : core_params()) {
      if (!p.info.live() || p.info.group() != "controller") continue;
      double v = p.get(s);
      if (control(p.info, &v)) refuse_if(editor_->set(p.info.key, v));
    }
  if (ImGui::CollapsingHeader("Navigation function", ImGuiTreeNodeFlags_DefaultOpen)) {
    // A drag of eps, k or the goal redraws coarse level sets until it settles.
    bool settled = false;
    for (const Param<SceneConfig>& p : core_params()) {
      if (!p.info.live() || p.info.group() != "nf") continue;
      const bool choice = p.info.type == ParamType::choice;
      double v = p.get(s);
      if (control(p.info, &v)) refuse_if(editor_->set(p.info.key, v, choice));
      settled |= !choice && ImGui::IsItemDeactivatedAfterEdit();
    }
    const Vec3 z = s.nf.z_goal;
    double goal[3] = {z[0], z[1], z[2]};
    if (ImGui::DragScalarN("goal p1 p2 alpha", ImGuiDataType_Double, goal, 3, 0.005f))
      refuse_if(editor_->set_goal({goal[0], goal[1], goal[2]}, false));
    settled |= ImGui::IsItemDeactivatedAfterEdit();
    if (settled) editor_->settle_nf();
  }
  if (lanes() > 1 &&
      ImGui::CollapsingHeader("Compared configurations", ImGuiTreeNodeFlags_DefaultOpen)) {
    for (int i = 1; i < lanes(); ++i) {
      ImGui::PushID(i);
      ImGui::Text("%d: %s", i + 1, lanes_[i].label.c_str());
      static constexpr std::string_view kOrientations[] = {"smooth", "non-smooth"};
      static constexpr std::string_view kKinds[] = {"new", "KR"};
      Scene& li = lanes_[i].scene;
      const ParamInfo& po = find_core_param("controller.orientation")->info;
      const ParamInfo& pk = find_core_param("nf.kind")->info;
      double o = *get_param(li, po.key), k = *get_param(li, pk.key);
      if (combo("orientation", po, &o, kOrientations)) refuse_if(editor_->set_lane(i, po.key, o));
      if (combo("NF", pk, &k, kKinds)) refuse_if(editor_->set_lane(i, pk.key, k));
      ImGui::PopID();
    }
  }
  const LaneState& st = lanes_[0].state;
  if (ImGui::CollapsingHeader("Robot and terrain", ImGuiTreeNodeFlags_DefaultOpen)) {
    // The back-end's live parameters (their descriptions were read when the lanes were made).
    for (auto [p, value] : st.params) {
      double v = value;
      if (control(*p, &v)) refuse_if(editor_->set(p->key, v));
    }
    // The seed of the random disturbance and noise: a new seed restarts the run (simulations
    // only: a robot or a recording has no seed).
    int seed = static_cast<int>(base_.sim.seed);
    if (!link_ && !timeline_) ImGui::InputInt("seed (restarts)", &seed);
    if (!link_ && !timeline_ && ImGui::IsItemDeactivatedAfterEdit() && seed >= 0) {
      sync_base();
      base_.sim.seed = static_cast<std::uint64_t>(seed);
      rebuild_sim();
    }
  }
  if (ImGui::CollapsingHeader("Prediction", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (ImGui::Checkbox("show", &settings_.ghost)) ghost_dirty_ = true;
    ImGui::SameLine();
    if (ImGui::Checkbox("from now", &settings_.ghost_from_now)) ghost_dirty_ = true;
    if (slider("horizon [s]", &settings_.ghost_horizon, 1, 60, false, "%.0f")) ghost_dirty_ = true;
    ImGui::Checkbox("field arrows", &settings_.field_arrows);
    ImGui::SameLine();
    ImGui::Checkbox("slice at camera alpha", &settings_.slice_camera);
  }
  ImGui::PopItemWidth();
  capability_panels_ui();
  readouts();
  ImGui::End();
}

void GuiApp::readouts() {
  if (!ImGui::CollapsingHeader("Readouts", ImGuiTreeNodeFlags_DefaultOpen)) return;
  const LaneState& st = lanes_[0].state;
  const Sample& c = st.current;
  const ControllerOutput& o = c.out;
  const bool ok = o.status == Status::ok;
  if (ImGui::BeginTable("readouts", 2, ImGuiTableFlags_SizingStretchProp)) {
    const auto row = readout_row;
    row("sim time", "%.2f s", c.t);
    if (!opts_.deterministic && !opts_.lockstep) {
      row("real-time factor", "%.2fx", sim_->measured_rtf.load());
      row("frame rate", "%.0f fps", ImGui::GetIO().Framerate);
      row("frame time", "%.1f ms median", frame_time_median(false));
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
    row("Upsilon2", "%.1f", editor_->upsilon2());
    ImGui::EndTable();
  }
  if (ok)
    ImGui::TextColored({0.3f, 0.8f, 0.3f, 1}, "landmark visible");
  else
    ImGui::TextColored({1, 0.35f, 0.3f, 1}, "LANDMARK LOST (%s): safe command",
                       to_string(o.status));
  if (st.stats.landmark_lost > 0) ImGui::Text("lost %d times this run", st.stats.landmark_lost);
  if (!st.saturated.empty())
    ImGui::TextColored({1, 0.7f, 0.2f, 1}, "command saturates: %s", st.saturated.c_str());
  if (sim_->paused) ImGui::TextColored({0.9f, 0.8f, 0.3f, 1}, "PAUSED");
  if (!message_.empty()) {
    ImGui::Separator();
    ImGui::PushTextWrapPos(0);
    ImGui::TextColored({1, 0.45f, 0.35f, 1}, "%s", message_.c_str());
    ImGui::PopTextWrapPos();
    if (ImGui::SmallButton("dismiss")) message_.clear();
  }
}

void GuiApp::task_views(const ImGuiIO& io) {
  const float top = ImGui::GetFrameHeight();
  const float x0 = settings_.left_width, x1 = io.DisplaySize.x - settings_.right_width;
  const float w = std::max(100.0f, x1 - x0) / lanes();
  for (int i = 0; i < lanes(); ++i) {
    LaneView& l = lanes_[i];
    ImGui::SetNextWindowPos({x0 + i * w, top}, ImGuiCond_Always);
    ImGui::SetNextWindowSize({w, io.DisplaySize.y - top}, ImGuiCond_Always);
    const std::string title = (lanes() > 1 ? l.label : std::string("Task view: ") + l.label) +
                              "###task" + std::to_string(i);
    ImGui::Begin(title.c_str(), nullptr,
                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                     ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoScrollbar |
                     ImGuiWindowFlags_NoScrollWithMouse | ImGuiWindowFlags_NoBringToFrontOnFocus);
    const ImVec2 p = ImGui::GetCursorScreenPos();
    const ImVec2 avail = ImGui::GetContentRegionAvail();
    l.rect = {p.x * fb_scale_, p.y * fb_scale_, std::max(1.0f, avail.x) * fb_scale_,
              std::max(1.0f, avail.y) * fb_scale_};
    if (!l.view_set) {
      l.view = render::default_view(l.rect, l.snap);
      l.view_set = true;
    }
    ImGui::InvisibleButton("canvas", {std::max(1.0f, avail.x), std::max(1.0f, avail.y)},
                           ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                               ImGuiButtonFlags_MouseButtonMiddle);
    task_view_input(l, io, i);
    ImGui::End();
  }
}

// Direct manipulation in a task view (pixel coordinates are framebuffer pixels).
void GuiApp::task_view_input(LaneView& l, const ImGuiIO& io, int lane) {
  const bool primary = lane == 0;
  const bool hovered = ImGui::IsItemHovered();
  const Vec2 mouse = to_vec(io.MousePos) * fb_scale_;
  const Vec2 world = l.view.pixel_to_world(l.rect, mouse);
  const Vec3 goal = l.scene.nf.z_goal;
  const BodyState& x = l.state.current.x;
  const double grab = 14.0 * fb_scale_;

  if (hovered && io.MouseWheel != 0)
    l.view.zoom_about(l.rect, mouse, std::pow(1.15, static_cast<double>(io.MouseWheel)));
  if (hovered && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
    l.view = render::default_view(l.rect, l.snap);
    return;
  }
  if (dragging_ != 0 && drag_lane_ != lane) return;  // another view has the pointer
  if (ImGui::IsItemActivated()) {
    drag_lane_ = lane;
    const double to_goal = (l.view.world_to_pixel(l.rect, goal.head<2>()) - mouse).norm();
    const double to_robot = (l.view.world_to_pixel(l.rect, {x.p1, x.p2}) - mouse).norm();
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Left))
      dragging_ = 4;
    else if (primary && to_goal < grab)
      dragging_ = 1;
    else if (primary && to_robot < grab * 1.5)
      dragging_ = sim_->paused ? 2 : 3;
    else
      dragging_ = 4;
  }
  if (!ImGui::IsItemActive()) {
    if (dragging_ == 1) editor_->settle_nf();
    if (dragging_ == 3) sim_->send(req::Shove{});
    if (ImGui::IsItemDeactivated()) dragging_ = 0;
    return;
  }
  switch (dragging_) {
    case 1: {  // the goal follows the pointer; refused outside V
      refuse_if(editor_->set_goal({world[0], world[1], goal[2]}, false));
      break;
    }
    case 2: {  // paused: set the start pose (Shift: turn it)
      BodyState s = lanes_[0].scene.initial;
      if (io.KeyShift) {
        s.theta = std::atan2(world[1] - s.p2, world[0] - s.p1);
      } else {
        s.p1 = world[0];
        s.p2 = world[1];
      }
      if (const std::string why = editor_->set_start(s); !why.empty())
        refuse(why);
      else
        base_.initial = s;
      break;
    }
    case 3: {  // running: a hand shoves the robot
      const Vec2 target = world;
      sim_->send(req::Shove{target});
      break;
    }
    case 4:
      l.view.pan_pixels(to_vec(io.MouseDelta) * fb_scale_);
      break;
    default:
      break;
  }
}

void GuiApp::image_panel() {
  const ImGuiIO& io = ImGui::GetIO();
  const float top = ImGui::GetFrameHeight();
  ImGui::SetNextWindowPos({io.DisplaySize.x - settings_.right_width, top}, ImGuiCond_Always);
  ImGui::SetNextWindowSize({settings_.right_width, settings_.image_height}, ImGuiCond_Always);
  ImGui::SetNextWindowSizeConstraints({240, 120},
                                      {io.DisplaySize.x * 0.6f, io.DisplaySize.y * 0.7f});
  ImGui::Begin("Camera image", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoScrollbar);
  settings_.right_width = ImGui::GetWindowWidth();
  settings_.image_height = ImGui::GetWindowHeight();
  const ImVec2 p = ImGui::GetCursorScreenPos(), a = ImGui::GetContentRegionAvail();
  image_rect_ = {p.x * fb_scale_, p.y * fb_scale_, std::max(1.0f, a.x) * fb_scale_,
                 std::max(1.0f, a.y) * fb_scale_};
  ImGui::End();
}

void GuiApp::plots_panel() {
  const ImGuiIO& io = ImGui::GetIO();
  const float top = ImGui::GetFrameHeight() + settings_.image_height;
  ImGui::SetNextWindowPos({io.DisplaySize.x - settings_.right_width, top}, ImGuiCond_Always);
  ImGui::SetNextWindowSize({settings_.right_width, io.DisplaySize.y - top}, ImGuiCond_Always);
  ImGui::Begin("Plots", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoScrollbar);
  const ImVec2 p = ImGui::GetCursorScreenPos(), a = ImGui::GetContentRegionAvail();
  plots_rect_ = {p.x * fb_scale_, p.y * fb_scale_, std::max(1.0f, a.x) * fb_scale_,
                 std::max(1.0f, a.y) * fb_scale_};
  ImGui::End();
}

void GuiApp::draw_views(int fb_w, int fb_h) {
  renderer_->begin_frame(fb_w, fb_h, true);
  for (int i = 0; i < lanes(); ++i) {
    LaneView& l = lanes_[i];
    render::TaskViewOptions o;
    o.view = l.view;
    o.slice = settings_.slice_camera ? render::Slice::camera : render::Slice::goal;
    o.field_arrows = settings_.field_arrows;
    o.interactive = interactive_;
    if (i == 0 && !ghost_samples_.empty()) {
      render::Polyline ghost;
      ghost.points.reserve(ghost_samples_.size());
      for (const Sample& g : ghost_samples_) ghost.points.emplace_back(g.x.p1, g.x.p2);
      ghost.label = settings_.ghost_from_now ? "prediction from now" : "prediction from start";
      o.extra.push_back(std::move(ghost));
    }
    renderer_->draw_task(l.rect, l.snap, o);
  }
  renderer_->draw_image(image_rect_, lanes_[0].snap);
  render::PlotOptions po;
  const double t = lanes_[0].snap.current.t;
  po.t_min = std::max(0.0, t - 20.0);
  po.t_max = std::max(20.0, t);
  renderer_->draw_plots(plots_rect_, lanes_[0].snap, po);
  renderer_->end_frame();
}

}  // namespace panservo::gui
