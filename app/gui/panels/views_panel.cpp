// The task views and their direct manipulation, the camera image and plots windows, drawing.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <string>
#include <utility>

#include "views_panel.hpp"

#include <GLFW/glfw3.h>  // key codes (Dear ImGui 1.86 indexes KeysDown by them)

#include "../scene_editor.hpp"
#include "panservo/render/renderer.hpp"
#include "panservo/render/views.hpp"
#include "widgets.hpp"

namespace panservo::gui {

namespace {

Vec2 to_vec(const ImVec2& v) {
  return {v.x, v.y};
}

// A comparison lane's colour in the plots and on its title.
render::Color lane_colour(int i) {
  static const render::Color kLanes[] = {
      {0.13f, 0.36f, 0.80f, 1}, {0.90f, 0.42f, 0.02f, 1}, {0.10f, 0.55f, 0.25f, 1}};
  return kLanes[i % 3];
}

// A comparison lane's own readouts and, when its robot does not move, why.
std::string lane_status(const LaneState& st) {
  const Sample& c = st.current;
  char buf[160];
  if (c.out.status != Status::ok) {
    std::snprintf(buf, sizeof buf, "LANDMARK LOST (%s): safe command", to_string(c.out.status));
    return buf;
  }
  const double speed = std::hypot(c.x.u1, c.out.cmd.u2);
  const char* why = c.out.phi < 1e-3          ? ", at the goal"
                    : speed < 1e-3 && c.t > 0 ? ", not moving: eps_angle stall or a limit"
                    : !st.saturated.empty()   ? ", saturating"
                                              : "";
  std::snprintf(buf, sizeof buf, "phi %.3g  eta %.3g%s", c.out.phi, c.out.eta, why);
  return buf;
}

}  // namespace

PANSERVO_PANEL(ViewsPanel, ViewsPanel::kName, Slot::window, 40, nullptr, false);

void ViewsPanel::keys(PanelContext& c) {
  if (typing_text()) return;
  const ImGuiIO& io = ImGui::GetIO();
  if (shortcut(GLFW_KEY_F)) reset_views();
  if (shortcut(GLFW_KEY_Z)) plots_freeze(plots_follow_);
  if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_D, false)) export_plots_csv(c.now.lanes[0], c.log);
  if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_P, false)) plots_png_ = true;
}

void ViewsPanel::draw(PanelContext& c) {
  now_t_ = c.now.drawn_time(0);
  views_.resize(c.now.lanes.size());
  task_views(c);
  image_window(c);
  plots_window_ui(c);
  other_views(c);
}

// Every registered view but the three laid out above reaches the GUI by its registration: an
// item of the View menu (appended to the menu panel's) opens it in a window of its own.
void ViewsPanel::list_others() {
  if (!others_.empty()) return;
  for (const render::View* v : render::views())
    if (v->options_type() != render::options_key<render::TaskViewOptions>() &&
        v->options_type() != render::options_key<render::ImageViewOptions>() &&
        v->options_type() != render::options_key<render::PlotOptions>())
      others_.push_back(OtherView{v, false, {}});
}

void ViewsPanel::other_views(PanelContext& c) {
  list_others();
  if (!others_.empty() && ImGui::BeginMainMenuBar()) {
    if (ImGui::BeginMenu("View")) {
      ImGui::Separator();
      for (OtherView& o : others_) {
        const std::string item = std::string(o.view->name()) + " view";
        ImGui::MenuItem(item.c_str(), nullptr, &o.open);
        if (ImGui::IsItemHovered())
          ImGui::SetTooltip("%.*s", static_cast<int>(o.view->description().size()),
                            o.view->description().data());
      }
      ImGui::EndMenu();
    }
    ImGui::EndMainMenuBar();
  }
  const float fb = c.fb_scale;
  for (OtherView& o : others_) {
    if (!o.open) continue;
    const std::string title = std::string(o.view->name()) + " view";
    ImGui::SetNextWindowPos({c.cols.left + 40, ImGui::GetFrameHeight() + 40},
                            ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize({480, 360}, ImGuiCond_FirstUseEver);
    if (ImGui::Begin(title.c_str(), &o.open,
                     ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoScrollbar |
                         ImGuiWindowFlags_NoSavedSettings)) {
      item_trace().window(title);
      const ImVec2 p = ImGui::GetCursorScreenPos(), a = ImGui::GetContentRegionAvail();
      o.rect = {p.x * fb, p.y * fb, std::max(1.0f, a.x) * fb, std::max(1.0f, a.y) * fb};
    } else {
      o.rect = {};
    }
    ImGui::End();
  }
}

bool ViewsPanel::show_view(const std::string& name, bool on) {
  list_others();
  for (OtherView& o : others_)
    if (o.view->name() == name) {
      o.open = on;
      return true;
    }
  return false;
}

void ViewsPanel::reset_views() {
  for (TaskView& v : views_) v.set = false;
}

Vec2 ViewsPanel::pixel_of(int lane, const Vec2& w) const {
  const TaskView& v = views_.at(static_cast<std::size_t>(lane));
  return v.view.world_to_pixel(v.rect, w);
}

std::string ViewsPanel::summary() const {
  return " | drags: goal " + std::to_string(goal_drags_) + " start " +
         std::to_string(start_drags_) + " shove " + std::to_string(shoves_);
}

void ViewsPanel::task_views(PanelContext& c) {
  const ImGuiIO& io = ImGui::GetIO();
  const int lanes = c.now.lane_count();
  const float top = ImGui::GetFrameHeight();
  const float x0 = c.cols.left, x1 = io.DisplaySize.x - c.cols.right;
  const float h = io.DisplaySize.y - top - c.status_h;
  // Side by side while each lane is at least 360 px wide, else stacked (1280x800: stacked).
  const bool stacked = lanes > 1 && std::max(100.0f, x1 - x0) / lanes < 360;
  const float w = stacked ? std::max(100.0f, x1 - x0) : std::max(100.0f, x1 - x0) / lanes;
  const float lh = stacked ? h / lanes : h;
  const float fb = c.fb_scale;
  for (int i = 0; i < lanes; ++i) {
    const LaneView& l = c.now.lanes[static_cast<std::size_t>(i)];
    TaskView& v = views_[static_cast<std::size_t>(i)];
    ImGui::SetNextWindowPos({stacked ? x0 : x0 + i * w, stacked ? top + i * lh : top},
                            ImGuiCond_Always);
    ImGui::SetNextWindowSize({w, lh}, ImGuiCond_Always);
    const std::string title =
        (lanes > 1 ? std::to_string(i + 1) + ": " + l.label  // its status: the view's note
                   : std::string("Task view: ") + l.label) +
        "###task" + std::to_string(i);
    const render::Color lc = lane_colour(i);  // a lane's title bar in its plots' colour
    const ImVec4 bar(lc.r * 0.75f, lc.g * 0.75f, lc.b * 0.75f, 1);
    const int coloured = lanes > 1 ? 2 : 0;
    if (coloured) {
      ImGui::PushStyleColor(ImGuiCol_TitleBg, bar);
      ImGui::PushStyleColor(ImGuiCol_TitleBgActive, bar);
    }
    ImGui::Begin(title.c_str(), nullptr,
                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                     ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoScrollbar |
                     ImGuiWindowFlags_NoScrollWithMouse | ImGuiWindowFlags_NoBringToFrontOnFocus);
    ImGui::PopStyleColor(coloured);
    const ImVec2 p = ImGui::GetCursorScreenPos();
    const ImVec2 avail = ImGui::GetContentRegionAvail();
    v.rect = {p.x * fb, p.y * fb, std::max(1.0f, avail.x) * fb, std::max(1.0f, avail.y) * fb};
    if (!v.set) {
      v.view = render::default_view(v.rect, l.snap);
      v.set = true;
    }
    ImGui::InvisibleButton("canvas", {std::max(1.0f, avail.x), std::max(1.0f, avail.y)},
                           ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                               ImGuiButtonFlags_MouseButtonMiddle);
    task_view_input(c, i);
    ImGui::End();
  }
}

// Direct manipulation in a task view (pixel coordinates are framebuffer pixels).
void ViewsPanel::task_view_input(PanelContext& c, int lane) {
  const ImGuiIO& io = ImGui::GetIO();
  const LaneView& l = c.now.lanes[static_cast<std::size_t>(lane)];
  TaskView& v = views_[static_cast<std::size_t>(lane)];
  const bool primary = lane == 0;
  const bool hovered = ImGui::IsItemHovered();
  const double fb = c.fb_scale;
  const Vec2 mouse = to_vec(io.MousePos) * fb;
  const Vec2 world = v.view.pixel_to_world(v.rect, mouse);
  const Vec3 goal = l.scene.nf.z_goal;
  const BodyState& x = l.snap.current.x;  // NaN when there is no robot to draw
  const double grab = 14.0 * fb;

  if (hovered && io.MouseWheel != 0)
    v.view.zoom_about(v.rect, mouse, std::pow(1.15, static_cast<double>(io.MouseWheel)));
  if (hovered && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
    v.view = render::default_view(v.rect, l.snap);
    return;
  }
  if (dragging_ != 0 && drag_lane_ != lane) return;  // another view has the pointer
  if (ImGui::IsItemActivated()) {
    drag_lane_ = lane;
    c.log.begin_gesture();  // a refused drag is told once, not on every motion
    const double to_goal = (v.view.world_to_pixel(v.rect, goal.head<2>()) - mouse).norm();
    const double to_robot = (v.view.world_to_pixel(v.rect, {x.p1, x.p2}) - mouse).norm();
    // Running, a press on the robot shoves it even where it stands on the goal (the goal can be
    // moved paused, or from the panel); paused, the nearer of the two is taken.
    const bool on_goal = primary && to_goal < grab;
    const bool on_robot = primary && to_robot < grab * 1.5 && std::isfinite(to_robot);
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Left))
      dragging_ = 4;
    else if (on_robot && (!c.now.paused || !on_goal || to_robot < to_goal))
      dragging_ = c.now.paused ? 2 : 3;
    else if (on_goal)
      dragging_ = 1;
    else
      dragging_ = 4;
    goal_drags_ += dragging_ == 1;
    start_drags_ += dragging_ == 2;
    shoves_ += dragging_ == 3;
  }
  if (!ImGui::IsItemActive()) {
    if (dragging_ == 1) c.editor.settle_nf();
    if (dragging_ == 3) c.editor.shove(std::nullopt);
    if (ImGui::IsItemDeactivated()) dragging_ = 0, c.log.end_gesture();
    return;
  }
  switch (dragging_) {
    case 1: {  // the goal follows the pointer; refused outside V
      c.log.refuse_if(c.editor.set_goal({world[0], world[1], goal[2]}, false));
      break;
    }
    case 2: {  // paused: set the start pose (Shift: turn it)
      BodyState s = l.scene.initial;
      if (io.KeyShift) {
        s.theta = std::atan2(world[1] - s.p2, world[0] - s.p1);
      } else {
        s.p1 = world[0];
        s.p2 = world[1];
      }
      c.log.refuse_if(c.editor.set_start(s));
      break;
    }
    case 3: {  // running: a hand shoves the robot
      c.editor.shove(world);
      break;
    }
    case 4:
      v.view.pan_pixels(to_vec(io.MouseDelta) * fb);
      break;
    default:
      break;
  }
}

void ViewsPanel::image_window(PanelContext& c) {
  const ImGuiIO& io = ImGui::GetIO();
  Columns& cols = c.cols;
  Settings& settings = c.settings;
  const float fb = c.fb_scale;
  const float top = ImGui::GetFrameHeight();
  ImGui::SetNextWindowPos({io.DisplaySize.x - cols.right, top}, ImGuiCond_Always);
  ImGui::SetNextWindowSize({cols.right, cols.image_h}, ImGuiCond_Always);
  ImGui::SetNextWindowSizeConstraints({std::min(240.0f, cols.right), 120},
                                      {io.DisplaySize.x * 0.6f, io.DisplaySize.y * 0.7f});
  ImGui::Begin("Camera image", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoScrollbar);
  if (const ImVec2 sz = ImGui::GetWindowSize();
      (sz.x != cols.right || sz.y != cols.image_h) && !cols.squeezed) {
    settings.right_width = cols.right = sz.x;
    settings.image_height = cols.image_h = sz.y;
  }
  const ImVec2 p = ImGui::GetCursorScreenPos(), a = ImGui::GetContentRegionAvail();
  // With a camera, its image beside the image line (as the "all" layout of panservo render).
  Camera* camera = c.now.caps.camera;
  const float iw = camera ? std::round(a.x * 0.54f) : a.x;
  image_rect_ = {p.x * fb, p.y * fb, std::max(1.0f, iw) * fb, std::max(1.0f, a.y) * fb};
  if (camera) {
    ImGui::SetCursorScreenPos({p.x + iw + 6, p.y});
    ImGui::PushStyleColor(ImGuiCol_ChildBg, ImVec4(0.10f, 0.10f, 0.12f, 1));
    ImGui::BeginChild("camera", {std::max(1.0f, a.x - iw - 6), std::max(1.0f, a.y)}, false,
                      ImGuiWindowFlags_NoScrollbar);
    camera_.draw(c.now.lanes[0].snap.camera.get());
    ImGui::EndChild();
    ImGui::PopStyleColor();
  }
  ImGui::End();
}

void ViewsPanel::plots_window_ui(PanelContext& c) {
  const ImGuiIO& io = ImGui::GetIO();
  const Columns& cols = c.cols;
  const float fb = c.fb_scale;
  const float top = ImGui::GetFrameHeight() + cols.image_h;
  ImGui::SetNextWindowPos({io.DisplaySize.x - cols.right, top}, ImGuiCond_Always);
  ImGui::SetNextWindowSize({cols.right, io.DisplaySize.y - top - c.status_h}, ImGuiCond_Always);
  ImGui::Begin("Plots", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoScrollbar);
  const ImVec2 p = ImGui::GetCursorScreenPos(), a = ImGui::GetContentRegionAvail();
  plots_rect_ = {p.x * fb, p.y * fb, std::max(1.0f, a.x) * fb, std::max(1.0f, a.y) * fb};
  // The title row's buttons, after the drawn title "Plots"; the plots' input area below them.
  const float row = ImGui::GetFrameHeight() + 6;
  ImGui::SetCursorScreenPos({p.x + 70, p.y + 4});
  ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.22f, 0.38f, 0.62f, 1));  // opaque: on a light
  ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 1, 1, 1));                // panel, readable
  // With their keys while the row has room, else short (the keys in their tooltips).
  const char* full[3] = {plots_follow_ ? "freeze (Z)" : "follow (Z)", "CSV (Ctrl+D)",
                         "PNG (Ctrl+P)"};
  const char* brief[3] = {plots_follow_ ? "freeze" : "follow", "CSV", "PNG"};
  const ImGuiStyle& st = ImGui::GetStyle();
  float need = 70 + 2 * st.ItemSpacing.x;
  for (const char* l : full) need += ImGui::CalcTextSize(l).x + 2 * st.FramePadding.x;
  const bool roomy = need <= a.x;
  const char* const* label = roomy ? full : brief;
  const char* const keys[3] = {"Z", "Ctrl+D", "Ctrl+P"};
  for (int k = 0; k < 3; ++k) {
    if (k > 0) ImGui::SameLine();
    const bool pressed = ImGui::SmallButton(label[k]);
    item_trace().item("button", brief[k] == std::string("follow") ? "freeze" : brief[k]);
    if (!roomy && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", keys[k]);
    if (!pressed) continue;
    if (k == 0) plots_freeze(plots_follow_);
    if (k == 1) export_plots_csv(c.now.lanes[0], c.log);
    if (k == 2) plots_png_ = true;
  }
  ImGui::PopStyleColor(2);
  ImGui::SetCursorScreenPos({p.x, p.y + row});
  ImGui::InvisibleButton("plots", {std::max(1.0f, a.x), std::max(1.0f, a.y - row)});
  plots_input(c);
  ImGui::End();
}

void ViewsPanel::plots_window(double* t0, double* t1) const {
  if (!plots_follow_) {
    *t0 = plots_t0_;
    *t1 = plots_t1_;
    return;
  }
  const double t = now_t_;
  *t0 = std::max(0.0, t - 20.0);
  *t1 = std::max(20.0, t);
}

void ViewsPanel::plots_freeze(bool on) {
  if (on) plots_window(&plots_t0_, &plots_t1_);
  plots_follow_ = !on;
  double t0, t1;
  plots_window(&t0, &t1);
  std::printf("gui: plots window %.4f %.4f s %s\n", t0, t1, on ? "frozen" : "following");
  std::fflush(stdout);
}

// The plots' mouse: hover readout, wheel zoom about the pointer, drag pan, double-click to
// follow the run again (pixel coordinates are framebuffer pixels).
void ViewsPanel::plots_input(PanelContext& c) {
  const ImGuiIO& io = ImGui::GetIO();
  const double fb = c.fb_scale;
  double ax0, aw, t0, t1;
  render::plot_time_axis(plots_rect_, &ax0, &aw);
  plots_window(&t0, &t1);
  plots_cursor_ = std::numeric_limits<double>::quiet_NaN();
  if (aw < 20 || !(t1 > t0)) return;
  const double mx = io.MousePos.x * fb;
  const double tm = t0 + (mx - ax0) / aw * (t1 - t0);  // the time under the pointer
  const bool over = ImGui::IsItemHovered() && mx >= ax0 && mx <= ax0 + aw;
  if (ImGui::IsItemHovered() && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
    plots_freeze(false);
    return;
  }
  const auto set_window = [&](double a, double b) {
    // Not before the run's start, at least 50 ms wide.
    if (b - a < 0.05) a = (a + b) / 2 - 0.025, b = a + 0.05;
    if (a < 0) b -= a, a = 0;
    plots_t0_ = a;
    plots_t1_ = b;
    plots_follow_ = false;
    std::printf("gui: plots window %.4f %.4f s frozen\n", a, b);
    std::fflush(stdout);
  };
  if (over && io.MouseWheel != 0) {  // zoom about the time under the pointer
    const double f = std::pow(1.15, -static_cast<double>(io.MouseWheel));
    set_window(tm - (tm - t0) * f, tm + (t1 - tm) * f);
  } else if (ImGui::IsItemActive() && io.MouseDelta.x != 0) {  // drag: pan
    const double dt = -io.MouseDelta.x * fb / aw * (t1 - t0);
    set_window(t0 + dt, t1 + dt);
  }
  if (!over) return;
  plots_cursor_ = tm;
  // The readout on standard output, each time the pointer reaches another sample.
  if (const Sample* q = render::plot_sample_at(c.now.lanes[0].snap, t0, t1, tm);
      q && q->t != plots_told_) {
    plots_told_ = q->t;
    std::printf(
        "gui: plots cursor t %.4f phi %.6g eta %.6g |e| %.6g theta_r %.6g v1 %.6g v3 %.6g u2 "
        "%.6g\n",
        q->t, q->out.phi, q->out.eta, q->out.e.norm(), q->out.theta_r, q->out.cmd.v1, q->out.cmd.v3,
        q->out.cmd.u2);
    std::fflush(stdout);
  }
}

bool ViewsPanel::export_plots_csv(const LaneView& lane, MessageLog& log) {
  char name[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(name, sizeof name, "panservo-plots-%Y%m%d-%H%M%S.csv", std::localtime(&now));
  double t0, t1;
  plots_window(&t0, &t1);
  std::FILE* f = std::fopen(name, "w");
  if (!f) {
    log.refuse(std::string("cannot write ") + name);
    return false;
  }
  std::fprintf(f, "t,phi,eta,e_norm,theta_r,v1,v3,u2,status\n");
  long n = 0;
  for (const Sample& q : lane.snap.trace) {
    if (q.t < t0 || q.t > t1) continue;
    std::fprintf(f, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%s\n", q.t, q.out.phi, q.out.eta,
                 q.out.e.norm(), q.out.theta_r, q.out.cmd.v1, q.out.cmd.v3, q.out.cmd.u2,
                 to_string(q.out.status));
    ++n;
  }
  const bool ok = std::fclose(f) == 0;
  if (!ok) {
    log.refuse(std::string("cannot write ") + name);
    return false;
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, "plots CSV %s: %ld samples, t %.3f to %.3f s", name, n, t0, t1);
  log.notify(Level::done, buf);
  return true;
}

void ViewsPanel::render(PanelContext& c) {
  for (int i = 0; i < c.now.lane_count(); ++i) render_task_view(c, i);
  render_image_and_plots(c);
  for (const OtherView& o : others_)
    if (o.open && o.rect.w > 1 && o.rect.h > 1)
      o.view->draw(c.renderer, o.rect, c.now.lanes[0].snap, render::ViewOptions{});
}

void ViewsPanel::render_task_view(PanelContext& c, int i) {
  const LaneView& l = c.now.lanes[static_cast<std::size_t>(i)];
  const TaskView& v = views_[static_cast<std::size_t>(i)];
  const int lanes = c.now.lane_count();
  render::TaskViewOptions o;
  o.view = v.view;
  o.slice = c.settings.slice_camera ? render::Slice::camera : render::Slice::goal;
  o.field_arrows = c.settings.field_arrows;
  o.interactive = c.now.interactive;
  if (i == 0) o.basin = c.now.basin;
  o.colorbar = i == 0;  // one colour bar, in lane 1: the levels are the same in every lane
  if (lanes > 1)        // the lane's readouts and why it stalls, wrapped under the view's title
    o.note = lane_status(l.state) + (l.ghost.why.empty() || l.state.current.out.phi < 1e-3
                                         ? std::string()
                                         : "; prediction " + l.ghost.why);
  // Where this run saturated a limit, lost the landmark, or saw eta rise.
  static const render::Color kColour[3] = {
      {1.0f, 0.55f, 0.0f, 1}, {0.85f, 0.05f, 0.05f, 1}, {0.55f, 0.10f, 0.75f, 1}};
  static const char* const kLabel[3] = {"command saturated", "landmark lost", "eta rose (Prop. 1)"};
  bool labelled[3] = {false, false, false};
  o.marks.reserve(l.events.size());
  for (const RunEvent& e : l.events) {
    render::Mark m;
    m.p = e.p;
    m.color = kColour[e.kind];
    m.shape = e.kind;
    if (!std::exchange(labelled[e.kind], true)) m.label = kLabel[e.kind];
    o.marks.push_back(std::move(m));
  }
  if (const Prediction& g = l.ghost; !g.samples.empty()) {
    render::Polyline ghost;
    ghost.points.reserve(g.samples.size());
    for (const Sample& q : g.samples) ghost.points.emplace_back(q.x.p1, q.x.p2);
    ghost.label = c.settings.ghost_from_now ? "prediction from now" : "prediction from start";
    o.extra.push_back(std::move(ghost));
    // Time ticks along the prediction, every second.
    double next = std::ceil(g.samples.front().t + 1e-9);
    for (const Sample& q : g.samples) {
      if (q.t + 1e-9 < next) continue;
      render::Mark m;
      m.p = {q.x.p1, q.x.p2};
      m.color = {0.85f, 0.2f, 0.75f, 0.9f};
      m.shape = 2;
      m.tag = std::to_string(static_cast<int>(std::lround(next))) + " s";
      o.marks.push_back(std::move(m));
      next += 1;
    }
    if (!g.why.empty()) {
      render::Mark m;  // where the prediction ends, with why
      m.p = {g.samples.back().x.p1, g.samples.back().x.p2};
      m.color = {0.85f, 0.2f, 0.75f, 1};
      m.shape = 1;
      m.tag = g.why;
      o.marks.push_back(std::move(m));
    }
  }
  render::draw(c.renderer, v.rect, l.snap, o);
}

void ViewsPanel::render_image_and_plots(PanelContext& c) {
  const std::vector<LaneView>& lanes = c.now.lanes;
  // The same views, found in the registry by their options type, as panservo render draws them.
  render::PlotOptions po;
  const double t = lanes[0].snap.current.t;
  plots_window(&po.t_min, &po.t_max);
  po.cursor_t = plots_cursor_;
  if (!plots_follow_) po.note = "frozen";
  render::draw(c.renderer, image_rect_, lanes[0].snap, render::ImageViewOptions{});
  po.saturated = lanes[0].saturated;
  for (const RunEvent& e : lanes[0].events)
    if (e.kind == RunEvent::eta_rise) po.eta_rises.push_back(e.t);
  if (lanes[0].state.sat_since >= 0) po.saturated.emplace_back(lanes[0].state.sat_since, t);
  if (!lanes[0].ghost.samples.empty()) po.predicted = &lanes[0].ghost.samples;
  if (c.now.lane_count() > 1)  // every lane in its colour, as its title in the task views
    for (int i = 0; i < c.now.lane_count(); ++i) {
      const LaneView& l = lanes[i];
      render::PlotRun run;
      run.trace = &l.snap.trace;
      run.predicted = l.ghost.samples.empty() ? nullptr : &l.ghost.samples;
      run.saturated = l.saturated;
      if (l.state.sat_since >= 0) run.saturated.emplace_back(l.state.sat_since, l.snap.current.t);
      run.color = lane_colour(i);
      run.label = l.label;
      po.runs.push_back(std::move(run));
    }
  render::draw(c.renderer, plots_rect_, lanes[0].snap, po);
}

}  // namespace panservo::gui
