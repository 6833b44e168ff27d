// The interactive GUI's frame: panels, controls, direct manipulation in the task view, the
// predicted trajectory, and the views drawn with render/. Independent of the window system:
// cmd_gui.cpp drives it from a GLFW window or from a headless EGL framebuffer.
#pragma once

#include <deque>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "panservo/core/capabilities.hpp"
#include "panservo/render/renderer.hpp"
#include "panservo/scene/scene.hpp"
#include "settings.hpp"
#include "sim_thread.hpp"
#include "sweep_job.hpp"

struct ImGuiIO;

namespace panservo::gui {
class SceneEditor;
struct SweepUi;
}  // namespace panservo::gui

namespace panservo {
class Timeline;
class LiveLink;
}  // namespace panservo

namespace panservo::gui {

struct GuiOptions {
  std::string scene_path;      // shown in the title and used by Save
  std::string robot;           // back-end spec overriding the scene's sim.plant
  bool lockstep = false;       // each frame advances the simulation by rtf / 60 s (deterministic)
  bool deterministic = false;  // hide wall-clock readouts (golden images)
  bool paused = false;         // start paused (--paused)
  std::string dump_ghost;      // write the final predicted trajectory as CSV here
};

// How much a message of the session matters (the Log window, notifications, status bar).
// `done` confirms work the user asked for (a file written): shown on screen like a warning.
enum class Level { info, done, warning, error };

struct LogLine {
  double wall = 0;   // ImGui's clock [s]
  double sim_t = 0;  // lane 1's simulated time then [s]
  Level level = Level::info;
  std::string text;
  int count = 1;  // the same message this many times in a row (coalesced)
};

// A lane's predicted run (the "ghost"): the closed loop run ahead with its parameters.
struct Prediction {
  std::vector<Sample> samples;
  bool coarse = false;  // the drag preview (the ideal plant at a coarser step)
  std::string why;      // why it stops short of the horizon (empty: it does not)
  std::string plant;    // the plant that predicted
  int saturated = 0;    // predicted ticks on which a command hits a limit
  long steps = 0;       // predicted ticks
};

// One compared configuration as the UI sees it.
struct LaneView {
  std::string label;
  Scene scene;  // the UI's copy of its parameters
  LaneState state;
  render::Snapshot snap;
  render::ViewTransform view;
  bool view_set = false;
  render::Rect rect;             // task view rectangle this frame (framebuffer pixels)
  std::vector<RunEvent> events;  // this run's saturations, landmark losses, eta rises
  std::vector<std::pair<double, double>> saturated;  // this run's saturated intervals [s]
  Prediction ghost;
};

// The window's columns this frame (docs/gui.md, "Layout"): the Controls on the left, the camera
// image and the plots on the right, the task views between, never narrower than a third of the
// window. The user's widths (Settings) are kept when they fit and squeezed in proportion when
// the window is too narrow; only a width the user drags is remembered.
struct Columns {
  float left = 0, right = 0, image_h = 0;  // [ImGui units]
  bool squeezed = false;                   // narrower than the user's widths
};
Columns columns(float display_w, float display_h, const Settings& s);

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

  // What the window system should do after this frame.
  bool quit_requested() const { return quit_; }
  bool screenshot_requested() { return std::exchange(screenshot_, false); }
  // An export of the plots as PNG was asked (Ctrl+P): true once, with the plots' rectangle in
  // framebuffer pixels (top-left origin).
  bool plots_png_requested(render::Rect* r) {
    *r = plots_rect_;
    return std::exchange(plots_png_, false);
  }
  // The plots' time window: the last 20 s of the run while it follows the run, else the window
  // frozen, zoomed (wheel) or panned (drag) to.
  void plots_window(double* t0, double* t1) const;
  // Stops (true) or resumes (false) following the run (key Z, View > Plots).
  void plots_freeze(bool on);
  // Writes the samples of lane 1 in the plots' window to panservo-plots-<time>.csv (Ctrl+D).
  bool export_plots_csv();
  const render::Rect& plots_rect() const { return plots_rect_; }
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
  // Sets a parameter by scene key, through the same path as its slider ("controller.k1").
  // Returns false (and shows why) when the key is unknown or the value refused.
  bool set_param(const std::string& key, double value);
  void toggle_pause();
  void set_compare(bool on);
  // Starts or stops writing lane 1's trace to panservo-trace-<time>.csv.
  void record_trace(bool on);
  // A replay's timeline to time t (paused).
  void scrub_to(double t);
  void request_step();
  void reset();

  // The window system reports how long the last frame's work took (UI, views, GL finish) [ms];
  // the readouts show the median of the last 120 and the summary the median of the run.
  void frame_time(double ms);
  double frame_time_median(bool whole_run) const;

  SimThread& sim() { return *sim_; }
  // The scene file shown (empty: the built-in default scene).
  const std::string& scene_path() const { return opts_.scene_path; }
  const LaneView& lane(int i) const { return lanes_[i]; }
  int lanes() const { return static_cast<int>(lanes_.size()); }
  const std::string& message() const { return message_; }
  // A message of the session: into the Log window, on standard output, and (warnings and
  // errors) as a notification over the task view for a few seconds.
  void notify(Level level, const std::string& text);
  const std::vector<LogLine>& log() const { return log_; }
  // Summary line printed when the GUI exits.
  std::string summary();
  // Writes the predicted trajectory as drawn, as a trace (the columns of panservo sim).
  void dump_ghost(const std::string& path);

  // The Sweep panel (panels/sweep_panel.cpp): shown or hidden; a sweep of lane 1's scene over
  // grid specs ("controller.k0=1:8:3", at most two) with `starts` starts and `seeds` seeds,
  // as the panel's Run button starts it (false and a message when refused).
  void show_sweep_panel(bool on);
  bool run_sweep(const std::vector<std::string>& axes, int starts, int seeds, int seed);
  void cancel_sweep();
  // The heatmap's metric by name (success_rate, lost_rate, settling_median, final_error,
  // effort); false when there is none of that name.
  bool set_sweep_metric(const std::string& name);
  // The centre of the heatmap's cell (ix along axis 1, iy along axis 2) as drawn in the last
  // frame, in ImGui's coordinates; false when there is no such cell on screen.
  bool sweep_cell_centre(int ix, int iy, float* x, float* y) const;
  // Loads a cell of the finished sweep: its values into the sliders, its worst run into the
  // views (as clicking the cell does).
  void load_sweep_cell(long cell);
  // The basin overlay of the task view on or off (key B).
  void set_basin(bool on);
  // Blocks until the sweep ("sweep") or a fresh basin map ("basin") is done (scripts' wait);
  // false on time-out.
  bool wait_for(const std::string& what, double timeout_s = 600);

  // Capability panels (app/gui/panels/panels.hpp), drawn when lane 1's back-end has theirs.
  void trace_panel();
  void timeline_panel();
  void link_panel();
  void camera_panel();
  void camera_contents();

 private:
  void rebuild_sim();
  void sync_base();
  void pull();
  void menu_bar();
  void controls_panel();
  void readouts();
  void task_views(const ImGuiIO& io);
  void task_view_input(LaneView& l, const ImGuiIO& io, int lane);
  void image_panel();
  void plots_panel();
  void plots_input(const ImGuiIO& io);
  void file_popups();
  void sweep_panel();
  void sweep_heatmap();
  void poll_sweep();
  void basin_update(bool force);
  void start_basin();
  void finish_basin(SweepJob::Result r);
  void capability_panels_ui();
  void status_bar();
  void notifications();
  void log_window();
  float status_height() const;  // the status bar's height [ImGui units]
  static std::string format_log_line(const LogLine& l);
  void watch_events();  // landmark loss, saturation onsets, link events -> notify
  // No measurement yet because the camera's first frame is still in flight (sensor.latency).
  bool waiting_for_first_frame(int lane) const;
  void find_robot();
  std::string robot_summary() const;
  void estop(bool engage);
  void push_gains_to_robot();

  void refuse(const std::string& why);
  void refuse_if(const std::string& why);  // when not empty
  void predict(bool coarse);               // every lane's
  void predict_lane(LaneView& l, bool coarse);
  static constexpr double kCoarseDt = 0.005;  // the preview's step while dragging [s]

  Scene base_;  // the scene as opened (comparison lanes derive from it)
  GuiOptions opts_;
  Settings& settings_;
  std::unique_ptr<SimThread> sim_;
  std::vector<LaneView> lanes_;
  std::unique_ptr<render::Renderer> renderer_;
  std::unique_ptr<SceneEditor> editor_;  // every parameter change goes through it

  Columns cols_;              // this frame's layout
  bool layout_told_ = false;  // the item trace has printed it
  render::Rect image_rect_, plots_rect_;
  float fb_scale_ = 1;
  bool ghost_dirty_ = true;   // the lanes' predictions are out of date
  bool interactive_ = false;  // a slider or the goal is being dragged
  int dragging_ = 0;          // 0 none, 1 goal, 2 robot (start pose), 3 shove, 4 pan
  int drag_lane_ = 0;         // the task view the drag started in
  int goal_drags_ = 0, start_drags_ = 0, shoves_ = 0;  // drags begun, by what they moved
  bool drag_refused_ = false;  // this drag was refused once: told once, not on every motion
  bool quit_ = false, screenshot_ = false, recording_ = false;
  bool plots_follow_ = true, plots_png_ = false;
  double plots_t0_ = 0, plots_t1_ = 20;  // the window when not following [s]
  double plots_cursor_ = std::numeric_limits<double>::quiet_NaN();  // the pointer's time [s]
  double plots_told_ = std::numeric_limits<double>::quiet_NaN();    // the readout last printed
  std::string message_;  // last refusal or error, shown in the status bar until dismissed
  std::vector<LogLine> log_;
  bool log_open_ = false;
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
  double message_time_ = 0;
  std::string open_path_, save_path_;
  bool open_popup_ = false, save_popup_ = false;
  long frames_ = 0;
  std::vector<std::string> dropped_;  // files dropped since the last frame
  std::vector<double> frame_ms_;      // every frame's work time [ms]
  std::vector<double> drag_ms_;       // the same, of the frames with a drag going on

  // Lane 1's back-end's capabilities (null when it has none) and the panels shown for them.
  LiveLink* link_ = nullptr;
  Timeline* timeline_ = nullptr;
  Camera* camera_ = nullptr;
  std::shared_ptr<struct CameraPanelState> camera_state_;  // camera_panel.cpp
  bool camera_window_ = false;  // the camera's image in a large window of its own
  std::vector<const struct CapabilityPanel*> panels_;
  bool panels_open_ = true;  // the panels' header is open
  bool estopped_ = false;
  bool trace_recording_ = false;
  std::string trace_path_;
  std::shared_ptr<req::SharedText> trace_error_ = std::make_shared<req::SharedText>();

  std::unique_ptr<SweepUi> sweep_ui_;  // the Sweep panel and the basin overlay
};

}  // namespace panservo::gui
