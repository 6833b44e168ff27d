#include "gui_app.hpp"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>

#include "panels/sweep_panel.hpp"
#include "panels/views_panel.hpp"
#include "panels/widgets.hpp"
#include "panservo/scene/keys.hpp"
#include "scene_editor.hpp"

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
  session_ = std::make_unique<SessionState>(lanes_, base_);
  panels_.reserve(panel_registry().size());
  for (const PanelInfo& info : panel_registry()) {
    panels_.push_back({&info, info.make()});
    if (info.slot == Slot::window) windows_.push_back(&panels_.back());
  }
  for (PanelEntry& e : panels_) {  // the two the layout and the scripts reach
    if (std::string_view(e.info->name) == ViewsPanel::kName)
      views_ = static_cast<ViewsPanel*>(e.panel.get());
    if (std::string_view(e.info->name) == SweepPanel::kName)
      sweep_ = static_cast<SweepPanel*>(e.panel.get());
  }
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
      base_, lanes_, *sim_, upsilon2,
      SceneEditor::Hooks{[this] { push_gains_to_robot(); }, [this] { ghost_dirty_ = true; }});
  trace_recording_ = false;
  lost_seen_.clear();
  sat_bursts_.clear();
  find_panels();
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
    log_.dismiss();
    log_.notify(Level::info, "opened " + path);
    return true;
  } catch (const std::exception& e) {
    log_.refuse(std::string("Could not open the scene; keeping the current one.\n") + e.what());
    return false;
  }
}

bool GuiApp::save_scene(const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << "# Saved by panservo gui (docs/scenes.md)\n" << write_scene(lanes_[0].scene);
  out.close();
  if (!out) {
    log_.refuse("Could not write " + path);
    return false;
  }
  opts_.scene_path = path;
  settings_.add_recent(path);
  log_.notify(Level::done, "saved " + path);
  return true;
}

// Pulls the newest samples of every lane into its snapshot.
void GuiApp::pull() {
  if (caps_.live_link) link_stats_ = caps_.live_link->stats();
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
    const bool no_robot = i == 0 && caps_.live_link && !link_stats_.link_up;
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
  // Lane 1's camera frame as the views draw it (a new one shared when it arrives).
  if (caps_.camera && caps_.camera->latest_frame(camera_frame_) &&
      (!lanes_[0].snap.camera || lanes_[0].snap.camera->index != camera_frame_.index))
    lanes_[0].snap.camera = std::make_shared<const CameraFrame>(std::move(camera_frame_));
  log_.set_sim_time(lanes_[0].state.current.t);
  watch_events();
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
    if (i == 0 && caps_.live_link && !link_stats_.link_up) lost_seen_[i] = st.stats.landmark_lost;
    // Nor before the camera's first frame can have arrived (its latency).
    if (session_->waiting_for_first_frame(i)) lost_seen_[i] = st.stats.landmark_lost;
    if (st.stats.landmark_lost > lost_seen_[i]) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%sLANDMARK LOST at t = %.2f s (%s): safe command",
                    who.c_str(), st.current.t, to_string(st.current.out.status));
      log_.notify(Level::warning, buf);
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
      log_.notify(Level::info, buf);
      b = SatBurst{};
    }
    if (!st.saturated.empty()) {
      if (!b.open) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "%scommand saturates: %s at t = %.2f s", who.c_str(),
                      st.saturated.c_str(), t);
        log_.notify(Level::warning, buf);
        b.open = true;
        b.t0 = t;
      }
      if (std::find(b.kinds.begin(), b.kinds.end(), st.saturated) == b.kinds.end())
        b.kinds.push_back(st.saturated);
      b.last = t;
    }
  }
  if (caps_.live_link)
    for (const std::string& line : caps_.live_link->take_log())
      log_.notify(Level::info, "link: " + line);
}

void GuiApp::drop_files(const std::vector<std::string>& paths) {
  dropped_.insert(dropped_.end(), paths.begin(), paths.end());
}

void GuiApp::set_compare(bool on) {
  if (settings_.compare == on) return;
  settings_.compare = on;
  base_ = editor_->edited_base();  // the first lane's edits: the lanes are made from them
  rebuild_sim();
  views_->reset_views();  // another layout: each view fits its own
}

// Before the simulation thread starts: the lanes are still this thread's.
void GuiApp::find_panels() {
  sim_->run_sync([&](std::vector<Lane>& l) { caps_ = l[0].session->backend().capabilities(); });
  sections_.clear();
  for (const PanelEntry& e : panels_)
    if (e.info->slot == Slot::section && (!e.info->applies || e.info->applies(caps_)))
      sections_.push_back(&e);
}

bool GuiApp::set_param(const std::string& key, double v) {
  if (key == "rtf" && std::isfinite(v)) {
    settings_.rtf = std::clamp(v, 0.01, 100.0);
    sim_->rtf = settings_.rtf;
    return true;
  }
  const std::string why = editor_->set(key, v);
  log_.refuse_if(why);
  return why.empty();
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
  sim_->send(req::RecordTrace{on ? trace_path_ : std::string(), trace_error_});
}

void GuiApp::scrub_to(double t) {
  if (!caps_.timeline) return;
  sim_->paused = true;  // scrubbing holds the replay where it was put
  // The simulation thread runs the controller over the recording up to t and publishes that
  // instant: the robot, readouts, plots and trajectory all come from it (SimThread, Seek).
  sim_->send(req::Seek{t});
}

std::string GuiApp::robot_summary() const {
  if (!caps_.live_link) return "";
  const LinkStats st = caps_.live_link->stats();
  return std::string(" | ") + to_string(st.side) + " in control | link " +
         (st.link_up ? "up" : "lost") + (st.link_up ? "" : " | no robot drawn");
}

void GuiApp::push_gains_to_robot() {
  if (caps_.live_link && !caps_.live_link->push_params(lanes_[0].scene.controller))
    log_.refuse("Gains not sent to the robot: each must be finite and positive.");
}

void GuiApp::frame_time(double ms) {
  frame_ms_.push_back(ms);
  if (interactive_) drag_ms_.push_back(ms);  // a goal or slider drag's frames
  recent_ms_ = frame_time_median(false);
}

double GuiApp::frame_period() {
  const bool working = std::any_of(panels_.begin(), panels_.end(),
                                   [](const PanelEntry& e) { return e.panel->working(); });
  // interactive_: this frame's goal drag or active item (build()).
  if (!working || interactive_ || ImGui::IsAnyMouseDown()) return 0;
  ++paced_frames_;
  return 1.0 / 30;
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
  out += views_->summary();
  const LaneState& st = lanes_[0].state;
  for (std::size_t k = 0; k < st.sat_kinds.size() && k < st.sat_ticks.size(); ++k)
    if (st.sat_ticks[k] > 0)
      out += " | saturated " + st.sat_kinds[k] + " " + std::to_string(st.sat_ticks[k]) + " ticks";
  out += " | log " + std::to_string(log_.lines().size()) + " messages";
  if (!drag_ms_.empty()) {
    std::vector<double> v = drag_ms_;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    std::snprintf(buf, sizeof buf, " | drag frame time median %.1f ms over %zu frames",
                  v[v.size() / 2], v.size());
    out += buf;
  }
  out += " | paced " + std::to_string(paced_frames_) + " frames";
  for (const PanelEntry& e : panels_)
    if (e.panel.get() != views_) out += e.panel->summary();
  if (!log_.message().empty()) {
    std::string m = log_.message();
    std::replace(m.begin(), m.end(), '\n', ' ');
    out += " | message: " + m;
  }
  return out;
}

void GuiApp::layout_columns() {
  const ImGuiIO& io = ImGui::GetIO();
  const Columns c = columns(io.DisplaySize.x, io.DisplaySize.y, settings_);
  if (c.left == cols_.left && c.right == cols_.right && c.image_h == cols_.image_h &&
      (!item_trace().on || layout_told_))
    return;
  cols_ = c;
  layout_told_ = item_trace().on;
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.0f %.0f controls 0 %.0f task %.0f %.0f right %.0f %.0f",
                io.DisplaySize.x, io.DisplaySize.y, c.left, c.left, io.DisplaySize.x - c.right,
                io.DisplaySize.x - c.right, io.DisplaySize.x);
  item_trace().layout(buf);
}

void GuiApp::refresh_session() {
  SessionState& n = *session_;
  n.scene_path = opts_.scene_path;
  n.caps = caps_;
  n.link = link_stats_;
  n.paused = sim_->paused;
  n.deterministic = opts_.deterministic;
  n.lockstep = opts_.lockstep;
  n.interactive = interactive_;
  n.measured_rtf = sim_->measured_rtf.load();
  n.frame_ms = recent_ms_;
  n.upsilon2 = editor_->upsilon2();
  n.recording = recording_;
  n.trace_recording = trace_recording_;
  n.trace_path = trace_path_;
  n.trace_error = trace_error_->get();
  n.basin_on = sweep_->basin_on();
  n.sweep_open = sweep_->open();
  n.plots_follow = views_->plots_follow();
}

PanelContext GuiApp::context() {
  return PanelContext{*editor_,  *session_,  cols_, ImGui::GetFrameHeight() + 4,
                      fb_scale_, *renderer_, log_,  settings_,
                      sections_, asks_};
}

namespace {
template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;
}  // namespace

void GuiApp::apply(const Ask& a) {
  std::visit(Overloaded{
                 [&](const ask::RealTime& o) { set_param("rtf", o.rtf); },
                 [&](const ask::Pause& p) { sim_->paused = p.on; },
                 [&](const ask::Step&) {
                   sim_->paused = true;
                   ++sim_->step_requests;
                 },
                 [&](const ask::Open& o) { open_scene(o.path); },
                 [&](const ask::Save& o) { save_scene(o.path); },
                 [&](const ask::Compare& o) { set_compare(o.on); },
                 [&](const ask::Screenshot&) { screenshot_ = true; },
                 [&](const ask::Quit&) { quit_ = true; },
                 [&](const ask::RecordVideo& o) { recording_ = o.on; },
                 [&](const ask::RecordTrace& o) { record_trace(o.on); },
                 [&](const ask::Seek& o) { scrub_to(o.t); },
                 [&](const ask::ResetViews&) { views_->reset_views(); },
                 [&](const ask::Basin& o) { set_basin(o.on); },
                 [&](const ask::SweepPanel& o) { sweep_->show(o.on); },
                 [&](const ask::FreezePlots& o) { views_->plots_freeze(o.on); },
                 [&](const ask::PlotsCsv&) { views_->export_plots_csv(lanes_[0], log_); },
                 [&](const ask::PlotsPng&) { views_->ask_plots_png(); },
                 [&](const ask::Predict&) { ghost_dirty_ = true; },
             },
             a);
}

// What the last panel asked, then a restart it asked of the editor; the session's state again
// when anything was done.
void GuiApp::apply_asks() {
  const bool asked = !asks_.empty();
  for (const Ask& a : std::exchange(asks_, {})) apply(a);
  auto r = editor_->take_restart();
  if (r) {
    base_ = std::move(r->base);
    rebuild_sim();
    if (r->reframe) views_->reset_views();
  }
  if (asked || r) refresh_session();
}

void GuiApp::build(float fb_scale) {
  fb_scale_ = fb_scale;
  ++frames_;
  typing_new_frame();
  for (const std::string& path : std::exchange(dropped_, {})) open_scene(path);
  pull();
  layout_columns();
  refresh_session();  // once a frame, and again after what a panel asked (apply_asks)
  {
    PanelContext c = context();
    for (PanelEntry* w : windows_) w->panel->keys(c);
    for (const PanelEntry* e : sections_) e->panel->keys(c);
  }
  apply_asks();
  for (PanelEntry* w : windows_) {
    PanelContext c = context();
    w->panel->draw(c);
    apply_asks();
  }
  for (PanelEntry* w : windows_) {
    PanelContext c = context();
    w->panel->overlay(c);
    apply_asks();
  }
  interactive_ = views_->dragging_goal() || ImGui::IsAnyItemActive();
  if (settings_.ghost &&
      (ghost_dirty_ || settings_.ghost_from_now || (lanes_[0].ghost.coarse && !interactive_))) {
    predict(interactive_);
    if (item_trace().on && !item_trace().committed.empty()) {
      std::printf("gui: predicted in the frame that committed %s\n",
                  item_trace().committed.c_str());
      std::fflush(stdout);
    }
  }
  if (!settings_.ghost)
    for (LaneView& l : lanes_) l.ghost = Prediction{};
  refresh_session();  // the frame's drag state
  PanelContext c = context();
  sweep_->basin_update(c, false);
  item_trace().end_frame();
}

void GuiApp::draw_views(int fb_w, int fb_h) {
  renderer_->begin_frame(fb_w, fb_h, true);
  PanelContext c = context();  // the session's state as build() left it
  session_->basin = sweep_->overlay_shown();
  for (PanelEntry* w : windows_) w->panel->render(c);
  session_->basin = nullptr;
  renderer_->end_frame();
}

bool GuiApp::plots_png_requested(render::Rect* r) {
  *r = views_->plots_rect();
  return views_->take_plots_png();
}

void GuiApp::plots_window(double* t0, double* t1) const {
  views_->plots_window(t0, t1);
}

const render::Rect& GuiApp::plots_rect() const {
  return views_->plots_rect();
}

bool GuiApp::show_view(const std::string& name, bool on) {
  return views_->show_view(name, on);
}

Vec2 GuiApp::lane_pixel(int i, const Vec2& w) const {
  return views_->pixel_of(i, w);
}

void GuiApp::show_sweep_panel(bool on) {
  sweep_->show(on);
}

bool GuiApp::run_sweep(const std::vector<std::string>& axes, int starts, int seeds, int seed) {
  PanelContext c = context();
  return sweep_->run(c, axes, starts, seeds, seed);
}

void GuiApp::cancel_sweep() {
  sweep_->cancel();
}

bool GuiApp::set_sweep_metric(const std::string& name) {
  return sweep_->set_metric(name, log_);
}

bool GuiApp::sweep_cell_centre(int ix, int iy, float* x, float* y) const {
  return sweep_->cell_centre(ix, iy, x, y);
}

void GuiApp::set_basin(bool on) {
  PanelContext c = context();
  sweep_->set_basin(c, on);
}

bool GuiApp::wait_for(const std::string& what, double timeout_s) {
  PanelContext c = context();
  return sweep_->wait_for(c, what, timeout_s);
}

}  // namespace panservo::gui
