// The interactive GUI's frame: the frame loop, the layout and the registry of panels
// (panels/panel.hpp), the lanes' samples and predictions. Independent of the window system:
// cmd_gui.cpp drives it from a GLFW window or from a headless EGL framebuffer.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lanes.hpp"
#include "message_log.hpp"
#include "panels/panel.hpp"
#include "panservo/render/renderer.hpp"
#include "settings.hpp"
#include "sim_thread.hpp"

namespace panservo::gui {

class SceneEditor;
class SweepPanel;
class ViewsPanel;

struct GuiOptions {
  std::string scene_path;      // shown in the title and used by Save
  std::string robot;           // back-end spec overriding the scene's sim.plant
  bool lockstep = false;       // each frame advances the simulation by rtf / 60 s (deterministic)
  bool deterministic = false;  // hide wall-clock readouts (golden images)
  bool paused = false;         // start paused (--paused)
  std::string dump_ghost;      // write the final predicted trajectory as CSV here
};

// Each frame pulls the simulation's samples, lets every panel that applies draw with its
// context, applies what they asked, and predicts.
class GuiApp {
 public:
  // Needs a current OpenGL 3.3 context and an ImGui context with its OpenGL back-end.
  GuiApp(const Scene& scene, const GuiOptions& opts, Settings& settings);
  ~GuiApp();

  // Builds this frame's UI (between ImGui::NewFrame and ImGui::Render). The window is
  // fb_scale times the size of ImGui's display in framebuffer pixels.
  void build(float fb_scale);
  // Draws the views into the bound framebuffer (after ImGui::Render, before ImGui's draw data).
  void draw_views(int fb_w, int fb_h);

  // This frame's shortest period [s], asked once a frame after build(): 1/30 while a panel's
  // computation runs and nobody holds a button or an item (the computation gets the cores
  // llvmpipe would draw with), else 0 (as fast as frames are drawn, or the display's refresh).
  // The 1/30 frames are counted in paced_frames().
  double frame_period();
  long paced_frames() const { return paced_frames_; }

  // What the window system should do after this frame.
  bool quit_requested() const { return quit_; }
  bool screenshot_requested() { return std::exchange(screenshot_, false); }
  // An export of the plots as PNG was asked (Ctrl+P): true once, with the plots' rectangle in
  // framebuffer pixels (top-left origin).
  bool plots_png_requested(render::Rect* r);
  // The plots' time window and rectangle (ViewsPanel).
  void plots_window(double* t0, double* t1) const;
  const render::Rect& plots_rect() const;
  bool recording() const { return recording_; }
  // The window-frame recording (File > Record video frames).
  void set_recording(bool on) { recording_ = on; }
  // Files dropped on the window: the first scene among them opens at the next frame.
  void drop_files(const std::vector<std::string>& paths);

  // Opens a scene file (menu, recent list, drag and drop). On error the message is shown in
  // the window and the current scene stays.
  bool open_scene(const std::string& path);
  // Writes lane 1's scene, with the UI's parameters, as TOML (File > Save scene as).
  bool save_scene(const std::string& path);
  // Sets a parameter by scene key through the same path as its slider ("controller.k1"), or
  // the real-time factor ("rtf"). Returns false (and shows why) when the key is unknown or the
  // value refused.
  bool set_param(const std::string& key, double value);
  void set_compare(bool on);
  // Starts or stops writing lane 1's trace to panservo-trace-<time>.csv.
  void record_trace(bool on);
  // A replay's timeline to time t (paused).
  void scrub_to(double t);

  // The window system reports how long the last frame's work took (UI, views, GL finish) [ms];
  // the readouts show the median of the last 120 and the summary the median of the run.
  void frame_time(double ms);
  double frame_time_median(bool whole_run) const;

  SimThread& sim() { return *sim_; }
  // The scene file shown (empty: the built-in default scene).
  const std::string& scene_path() const { return opts_.scene_path; }
  const LaneView& lane(int i) const { return lanes_[static_cast<std::size_t>(i)]; }
  int lanes() const { return static_cast<int>(lanes_.size()); }
  // Opens or closes a registered view's own window (View menu; ViewsPanel::show_view).
  bool show_view(const std::string& name, bool on);
  // Where world point w is drawn in lane i's task view [framebuffer pixels].
  Vec2 lane_pixel(int i, const Vec2& w) const;
  MessageLog& log() { return log_; }
  // Summary line printed when the GUI exits.
  std::string summary();
  // Writes the predicted trajectory as drawn, as a trace (the columns of panservo sim).
  void dump_ghost(const std::string& path);

  // The Sweep panel (panels/sweep_panel.hpp), as scripts drive it.
  void show_sweep_panel(bool on);
  bool run_sweep(const std::vector<std::string>& axes, int starts, int seeds, int seed);
  void cancel_sweep();
  bool set_sweep_metric(const std::string& name);
  bool sweep_cell_centre(int ix, int iy, float* x, float* y) const;
  void set_basin(bool on);
  // Blocks until the sweep ("sweep") or a fresh basin map ("basin") is done (scripts' wait);
  // false on time-out.
  bool wait_for(const std::string& what, double timeout_s = 600);

 private:
  void rebuild_sim();
  void find_panels();
  void pull();
  void layout_columns();
  PanelContext context();  // for the panels, with this frame's session
  void refresh_session();
  void apply(const Ask& a);
  void apply_asks();
  void watch_events();  // landmark loss, saturation onsets, link events -> log
  std::string robot_summary() const;
  void push_gains_to_robot();
  void predict(bool coarse);  // every lane's
  void predict_lane(LaneView& l, bool coarse);
  static constexpr double kCoarseDt = 0.005;  // the preview's step while dragging [s]

  Scene base_;  // the scene as opened (comparison lanes derive from it)
  GuiOptions opts_;
  Settings& settings_;
  std::unique_ptr<SimThread> sim_;
  std::vector<LaneView> lanes_;
  std::unique_ptr<render::Renderer> renderer_;
  std::unique_ptr<SceneEditor> editor_;  // every scene change goes through it
  MessageLog log_;

  // The registry's panels, made once; the windows and the sections that apply to lane 1's
  // back-end; the two that scripts and the layout reach.
  std::vector<PanelEntry> panels_;
  std::vector<PanelEntry*> windows_;
  std::vector<const PanelEntry*> sections_;
  ViewsPanel* views_ = nullptr;
  SweepPanel* sweep_ = nullptr;
  std::vector<Ask> asks_;
  std::unique_ptr<SessionState> session_;

  Columns cols_;              // this frame's layout
  bool layout_told_ = false;  // the item trace has printed it
  float fb_scale_ = 1;
  bool ghost_dirty_ = true;   // the lanes' predictions are out of date
  bool interactive_ = false;  // a slider or the goal is being dragged
  bool quit_ = false, screenshot_ = false, recording_ = false;
  long frames_ = 0;
  std::vector<std::string> dropped_;  // files dropped since the last frame
  std::vector<double> frame_ms_;      // every frame's work time [ms]
  double recent_ms_ = 0;              // the median of the last 120 (the readouts')
  long paced_frames_ = 0;             // frames given a 30 Hz period (frame_period)
  std::vector<double> drag_ms_;       // the same, of the frames with a drag going on

  Capabilities caps_;           // lane 1's back-end's
  CameraFrame camera_frame_;    // its camera's latest frame, when it has one
  LinkStats link_stats_;        // lane 1's link now (when it has one), read once a frame
  std::vector<int> lost_seen_;  // per lane: landmark losses already told
  // Per lane: the burst of saturation going on (ticks that saturate with less than 2 s of
  // simulated time between them), told once when it starts and summed up when it ends.
  struct SatBurst {
    std::vector<std::string> kinds;  // in the order first seen
    double t0 = 0, last = 0;         // its first and latest saturated instants [s]
    bool open = false;
  };
  std::vector<SatBurst> sat_bursts_;
  bool trace_recording_ = false;
  std::string trace_path_;
  std::shared_ptr<req::SharedText> trace_error_ = std::make_shared<req::SharedText>();
};

}  // namespace panservo::gui
