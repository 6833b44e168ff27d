#include "gui_app.hpp"
#include "panservo/scene/keys.hpp"

#include <GLFW/glfw3.h>  // key codes (Dear ImGui 1.86 indexes KeysDown by them)
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "panels/panels.hpp"
#include "panels/widgets.hpp"
#include "scene_editor.hpp"
#include "sweep_ui.hpp"

namespace panservo::gui {

namespace {

constexpr std::size_t kMaxTrace = 20000;  // samples kept per lane for the views

std::string_view name_of(NfKind k) {
  return param_info(keys::kNfKind).choices[static_cast<std::size_t>(k)];
}
std::string_view name_of(Orientation o) {
  return param_info(keys::kOrientation).choices[static_cast<std::size_t>(o)];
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

}  // namespace

Columns columns(float w, float h, const Settings& s) {
  constexpr float kMinLeft = 200, kMinRight = 220;
  Columns c;
  c.left = std::clamp(s.left_width, kMinLeft, std::max(kMinLeft, w * 0.45f));
  c.right = std::clamp(s.right_width, kMinRight, std::max(kMinRight, w * 0.5f));
  const float task = std::max(240.0f, w / 3);
  if (c.left + c.right + task > w) {
    const float k = std::max(0.0f, w - task) / (c.left + c.right);
    c.left *= k;
    c.right *= k;
    c.squeezed = true;
  }
  c.image_h = std::clamp(s.image_height, 120.0f, std::max(120.0f, h * 0.45f));
  c.squeezed |= c.image_h < s.image_height;
  return c;
}

GuiApp::GuiApp(const Scene& scene, const GuiOptions& opts, Settings& settings)
    : base_(scene), opts_(opts), settings_(settings) {
  renderer_ = std::make_unique<render::Renderer>();
  sweep_ui_ = std::make_unique<SweepUi>();
  rebuild_sim();
  if (opts_.paused) sim_->paused = true;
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
  lost_seen_.clear();
  sat_bursts_.clear();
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
    notify(Level::info, "opened " + path);
    return true;
  } catch (const std::exception& e) {
    refuse(std::string("Could not open the scene; keeping the current one.\n") + e.what());
    return false;
  }
}

void GuiApp::refuse(const std::string& why) {
  message_ = why;
  message_time_ = ImGui::GetTime();
  // A gesture (a drag of the goal or the start) is refused once, not on every motion.
  if (dragging_ != 0 && std::exchange(drag_refused_, true)) return;
  notify(Level::error, why);
}

// Pulls the newest samples of every lane into its snapshot.
void GuiApp::pull() {
  if (link_) link_stats_ = link_->stats();
  for (int i = 0; i < lanes(); ++i) {
    LaneView& l = lanes_[i];
    const int gen = l.state.generation;
    sim_->drain(i, l.state);
    if (gen != l.state.generation) l.snap.trace.clear(), l.events.clear(), l.saturated.clear();
    l.saturated.insert(l.saturated.end(), l.state.fresh_spans.begin(), l.state.fresh_spans.end());
    l.state.fresh_spans.clear();
    l.events.insert(l.events.end(), l.state.fresh_events.begin(), l.state.fresh_events.end());
    l.state.fresh_events.clear();
    // A live robot with no link: no robot is drawn (its pose would be a guess), and samples of
    // that time are not drawn as a trajectory.
    const bool no_robot = i == 0 && link_ && !link_stats_.link_up;
    if (no_robot) l.state.fresh.clear();
    l.snap.trace.insert(l.snap.trace.end(), l.state.fresh.begin(), l.state.fresh.end());
    l.state.fresh.clear();
    if (l.snap.trace.size() > kMaxTrace + 2000)
      l.snap.trace.erase(l.snap.trace.begin(), l.snap.trace.end() - kMaxTrace);
    l.snap.current = l.state.current;
    if (no_robot) {
      l.snap.current.x.p1 = l.snap.current.x.p2 = std::numeric_limits<double>::quiet_NaN();
      l.snap.current.valid = false;
    }
    l.snap.slab_poses = l.state.slab_poses;
    l.snap.slab_starts = l.state.slab_starts;
    l.snap.limits = l.state.limits;
    l.snap.nf = l.scene.nf;
    l.snap.controller = l.scene.controller;
  }
  watch_events();
}

bool GuiApp::waiting_for_first_frame(int lane) const {
  const LaneView& l = lanes_[lane];
  return l.state.current.out.status != Status::ok &&
         l.state.current.t < l.scene.frames.latency - 1e-9;
}

// Landmark losses, saturation onsets and link events become messages of the session.
void GuiApp::watch_events() {
  constexpr double kSatBurstGap = 2.0;  // [s] of simulated time without saturation
  lost_seen_.resize(lanes_.size(), 0);
  sat_bursts_.resize(lanes_.size());
  for (int i = 0; i < lanes(); ++i) {
    const LaneState& st = lanes_[i].state;
    const std::string who = lanes() > 1 ? "lane " + std::to_string(i + 1) + ": " : "";
    if (st.stats.landmark_lost < lost_seen_[i]) lost_seen_[i] = 0;  // a reset
    // With no link there is no landmark to lose: the status bar says NO ROBOT instead.
    if (i == 0 && link_ && !link_stats_.link_up) lost_seen_[i] = st.stats.landmark_lost;
    // Nor before the camera's first frame can have arrived (its latency).
    if (waiting_for_first_frame(i)) lost_seen_[i] = st.stats.landmark_lost;
    if (st.stats.landmark_lost > lost_seen_[i]) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%sLANDMARK LOST at t = %.2f s (%s): safe command",
                    who.c_str(), st.current.t, to_string(st.current.out.status));
      notify(Level::warning, buf);
      lost_seen_[i] = st.stats.landmark_lost;
    }
    // A burst of saturation is told once, when it starts (it may chatter every tick and
    // alternate between limits); when it ends, one line in the log sums it up.
    SatBurst& b = sat_bursts_[i];
    const double t = st.current.t;
    if (b.open && (t < b.last || t - b.last > kSatBurstGap)) {  // ended, or a reset
      std::string kinds;
      for (const std::string& k : b.kinds) kinds += (kinds.empty() ? "" : ", ") + k;
      char buf[200];
      std::snprintf(buf, sizeof buf, "%ssaturated from t = %.2f to %.2f s: %s", who.c_str(), b.t0,
                    b.last, kinds.c_str());
      notify(Level::info, buf);
      b = SatBurst{};
    }
    if (!st.saturated.empty()) {
      if (!b.open) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "%scommand saturates: %s at t = %.2f s", who.c_str(),
                      st.saturated.c_str(), t);
        notify(Level::warning, buf);
        b.open = true;
        b.t0 = t;
      }
      if (std::find(b.kinds.begin(), b.kinds.end(), st.saturated) == b.kinds.end())
        b.kinds.push_back(st.saturated);
      b.last = t;
    }
  }
  if (link_)
    for (const std::string& line : link_->take_log()) notify(Level::info, "link: " + line);
}

void GuiApp::drop_files(const std::vector<std::string>& paths) {
  dropped_.insert(dropped_.end(), paths.begin(), paths.end());
}

void GuiApp::set_compare(bool on) {
  if (settings_.compare == on) return;
  settings_.compare = on;
  sync_base();
  rebuild_sim();
  for (LaneView& l : lanes_) l.view_set = false;  // another layout: each view fits its own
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
    camera_ = b.camera();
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
  if (key == keys::kGoalAlpha) {  // with the rest of the goal, checked to lie in V
    Vec3 z = lanes_[0].scene.nf.z_goal;
    z[2] = v;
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

void GuiApp::frame_time(double ms) {
  frame_ms_.push_back(ms);
  if (interactive_) drag_ms_.push_back(ms);  // a goal or slider drag's frames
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
  std::int64_t ticks = 0;
  std::string backend;
  sim_->run_sync([&](std::vector<Lane>& l) {
    g = l[0].session->controller().config().gains;
    goal = l[0].session->controller().nf().z_goal;
    x = l[0].session->backend().state();
    x0 = l[0].scene.initial;
    t = l[0].session->backend().time();
    ticks = l[0].session->runner().stats().ticks;
    backend = l[0].session->backend().name();
  });
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "gui: %ld frames | sim t %.3f s | robot moved %.4f m from its start | goal "
                "(%.4f, %.4f, %.4f) | start (%.4f, %.4f, %.4f) | k0 %g k1 %g eps_angle %g | "
                "ghost %zu points | frame time median %.1f ms",
                frames_, t, std::hypot(x.p1 - x0.p1, x.p2 - x0.p2), goal[0], goal[1], goal[2],
                x0.p1, x0.p2, x0.theta, g.k0, g.k1, g.eps_angle, lanes_[0].ghost.samples.size(),
                frame_time_median(true));
  std::string out = buf;
  out += " | ticks " + std::to_string(ticks) + " | lanes " + std::to_string(lanes()) +
         " | backend " + backend;
  if (lanes() > 1) {
    out += " | lane ghosts";
    for (const LaneView& l : lanes_) out += " " + std::to_string(l.ghost.samples.size());
  }
  out += robot_summary();
  // What the last frame drew, to compare with the simulation's state above.
  const Sample& d = lanes_[0].snap.current;
  std::snprintf(buf, sizeof buf, " | drawn t %.3f robot (%.4f, %.4f) |e| %.4f theta_r %.4f", d.t,
                d.x.p1, d.x.p2, d.out.e.norm(), d.out.theta_r);
  out += buf;
  out += " | drags: goal " + std::to_string(goal_drags_) + " start " +
         std::to_string(start_drags_) + " shove " + std::to_string(shoves_);
  const LaneState& st = lanes_[0].state;
  for (std::size_t k = 0; k < st.sat_kinds.size() && k < st.sat_ticks.size(); ++k)
    if (st.sat_ticks[k] > 0)
      out += " | saturated " + st.sat_kinds[k] + " " + std::to_string(st.sat_ticks[k]) + " ticks";
  out += " | log " + std::to_string(log_.size()) + " messages";
  if (!drag_ms_.empty()) {
    std::vector<double> v = drag_ms_;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    std::snprintf(buf, sizeof buf, " | drag frame time median %.1f ms over %zu frames",
                  v[v.size() / 2], v.size());
    out += buf;
  }
  if (estopped_) out += " | e-stop engaged";
  if (sweep_ui_->basin_on && sweep_ui_->have_overlay) {
    std::string b = sweep_ui_->overlay.label;
    std::replace(b.begin(), b.end(), '\n', ' ');
    out += " | " + b + (sweep_ui_->overlay.stale ? " (stale)" : "");
  }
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
  typing_new_frame();
  for (const std::string& path : std::exchange(dropped_, {})) open_scene(path);
  pull();
  const ImGuiIO& io = ImGui::GetIO();
  if (const Columns c = columns(io.DisplaySize.x, io.DisplaySize.y, settings_);
      c.left != cols_.left || c.right != cols_.right || c.image_h != cols_.image_h ||
      (item_trace().on && !layout_told_)) {
    cols_ = c;
    layout_told_ = item_trace().on;
    char buf[160];
    std::snprintf(buf, sizeof buf, "%.0f %.0f controls 0 %.0f task %.0f %.0f right %.0f %.0f",
                  io.DisplaySize.x, io.DisplaySize.y, c.left, c.left, io.DisplaySize.x - c.right,
                  io.DisplaySize.x - c.right, io.DisplaySize.x);
    item_trace().layout(buf);
  }

  if (!typing_text()) {
    if (ImGui::IsKeyPressed(GLFW_KEY_SPACE, false)) toggle_pause();
    if (ImGui::IsKeyPressed(GLFW_KEY_S, true)) request_step();
    if (ImGui::IsKeyPressed(GLFW_KEY_R, false)) reset();
    if (ImGui::IsKeyPressed(GLFW_KEY_F, false))
      for (LaneView& l : lanes_) l.view_set = false;
    if (ImGui::IsKeyPressed(GLFW_KEY_B, false)) set_basin(!sweep_ui_->basin_on);
    if (ImGui::IsKeyPressed(GLFW_KEY_Z, false)) plots_freeze(plots_follow_);
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_D, false)) export_plots_csv();
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_P, false)) plots_png_ = true;
  }
  if (ImGui::IsKeyPressed(GLFW_KEY_F12, false)) screenshot_ = true;

  menu_bar();
  status_bar();
  controls_panel();
  task_views(io);
  image_panel();
  plots_panel();
  file_popups();
  sweep_panel();
  log_window();
  notifications();

  interactive_ = dragging_ == 1 || ImGui::IsAnyItemActive();
  if (settings_.ghost &&
      (ghost_dirty_ || settings_.ghost_from_now || (lanes_[0].ghost.coarse && !interactive_)))
    predict(interactive_);
  if (!settings_.ghost)
    for (LaneView& l : lanes_) l.ghost = Prediction{};
  basin_update(false);
  item_trace().end_frame();
}

}  // namespace panservo::gui
