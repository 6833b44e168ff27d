// The task views and their direct manipulation, the camera image and plots windows, drawing.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "../gui_app.hpp"
#include "../scene_editor.hpp"
#include "../sweep_ui.hpp"
#include "panservo/render/views.hpp"

namespace panservo::gui {

namespace {

Vec2 to_vec(const ImVec2& v) {
  return {v.x, v.y};
}

}  // namespace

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
  // The basin overlay (lane 1's parameters): the last map, or while the first is computed, a
  // note saying so.
  const SweepUi& su = *sweep_ui_;
  render::BasinOverlay computing;
  const render::BasinOverlay* basin = nullptr;
  if (su.basin_on) {
    computing.label = su.basin_status.empty() ? "basin: computing" : "basin: " + su.basin_status;
    basin = su.have_overlay ? &su.overlay : &computing;
  }
  for (int i = 0; i < lanes(); ++i) {
    LaneView& l = lanes_[i];
    render::TaskViewOptions o;
    o.view = l.view;
    o.slice = settings_.slice_camera ? render::Slice::camera : render::Slice::goal;
    o.field_arrows = settings_.field_arrows;
    o.interactive = interactive_;
    if (i == 0) o.basin = basin;
    if (i == 0 && !ghost_samples_.empty()) {
      render::Polyline ghost;
      ghost.points.reserve(ghost_samples_.size());
      for (const Sample& g : ghost_samples_) ghost.points.emplace_back(g.x.p1, g.x.p2);
      ghost.label = settings_.ghost_from_now ? "prediction from now" : "prediction from start";
      o.extra.push_back(std::move(ghost));
    }
    render::ViewOptions vo;
    vo.task = std::move(o);
    render::view_named("task").draw(*renderer_, l.rect, l.snap, vo);
  }
  // The same views, found by name, as panservo render --view draws them.
  render::ViewOptions vo;
  const double t = lanes_[0].snap.current.t;
  vo.plots.t_min = std::max(0.0, t - 20.0);
  vo.plots.t_max = std::max(20.0, t);
  render::view_named("image").draw(*renderer_, image_rect_, lanes_[0].snap, vo);
  render::view_named("plots").draw(*renderer_, plots_rect_, lanes_[0].snap, vo);
  renderer_->end_frame();
}

}  // namespace panservo::gui
