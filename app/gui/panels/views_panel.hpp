// The views panel: the task views and their direct manipulation, the camera image and the
// plots windows, and the views drawn into them with render/ (docs/gui.md, "The views").
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "camera_image.hpp"
#include "panel.hpp"
#include "panservo/render/views.hpp"

namespace panservo::gui {

class ViewsPanel : public Panel {
 public:
  static constexpr const char* kName = "views";

  void keys(PanelContext& c) override;
  void draw(PanelContext& c) override;
  void render(PanelContext& c) override;
  std::string summary() const override;

  // Every task view back to its default framing (key F).
  void reset_views();
  // Where world point w of lane i's task view is drawn [framebuffer pixels].
  Vec2 pixel_of(int lane, const Vec2& w) const;
  // The plots' time window: the last 20 s of the run while it follows the run, else the window
  // frozen, zoomed (wheel) or panned (drag) to.
  void plots_window(double* t0, double* t1) const;
  bool plots_follow() const { return plots_follow_; }
  // Stops (true) or resumes (false) following the run (key Z, View > Plots).
  void plots_freeze(bool on);
  // Writes the samples of lane 1 in the plots' window to panservo-plots-<time>.csv (Ctrl+D).
  bool export_plots_csv(const LaneView& lane, MessageLog& log);
  const render::Rect& plots_rect() const { return plots_rect_; }
  // An export of the plots as PNG was asked (Ctrl+P): true once.
  bool take_plots_png() { return std::exchange(plots_png_, false); }
  void ask_plots_png() { plots_png_ = true; }
  // Opens or closes a registered view the panel does not lay out itself (View menu); false
  // when there is none of that name.
  bool show_view(const std::string& name, bool on);
  // The goal is being dragged (its level sets are drawn coarse).
  bool dragging_goal() const { return dragging_ == 1; }

 private:
  struct TaskView {
    render::ViewTransform view;
    bool set = false;   // framed (else framed on the next frame)
    render::Rect rect;  // this frame's rectangle [framebuffer pixels]
  };
  void task_views(PanelContext& c);
  void task_view_input(PanelContext& c, int lane);
  void image_window(PanelContext& c);
  void plots_window_ui(PanelContext& c);
  void plots_input(PanelContext& c);
  void render_task_view(PanelContext& c, int lane);
  void render_image_and_plots(PanelContext& c);
  void other_views(PanelContext& c);
  void list_others();

  // A registered view this panel does not lay out itself (render/views.hpp): listed in the View
  // menu, shown in a window of its own with its options' defaults.
  struct OtherView {
    const render::View* view;
    bool open = false;
    render::Rect rect;  // this frame's [framebuffer pixels]
  };
  std::vector<OtherView> others_;

  std::vector<TaskView> views_;  // one per lane
  int dragging_ = 0;             // 0 none, 1 goal, 2 robot (start pose), 3 shove, 4 pan
  int drag_lane_ = 0;            // the task view the drag started in
  int goal_drags_ = 0, start_drags_ = 0, shoves_ = 0;  // drags begun, by what they moved
  render::Rect image_rect_, plots_rect_;
  bool plots_follow_ = true, plots_png_ = false;
  double plots_t0_ = 0, plots_t1_ = 20;  // the window when not following [s]
  double now_t_ = 0;                     // lane 1's time in the last frame [s]
  double plots_cursor_ = std::numeric_limits<double>::quiet_NaN();  // the pointer's time [s]
  double plots_told_ = std::numeric_limits<double>::quiet_NaN();    // the readout last printed
  CameraImage camera_;  // beside the image line, with a camera
};

}  // namespace panservo::gui
