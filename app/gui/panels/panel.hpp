// A panel of the GUI is a part: its own class (its state and its draw), registered in its own
// file with PANSERVO_PANEL, and given a narrow context each frame: the scene editor (the only
// way to change the scene), the latest state of the session, the renderer, the message log,
// and a way to ask the window for what is not the scene's (open a file, pause, quit). GuiApp
// keeps the frame loop, the layout and the registry (docs/gui.md, "Panels").
#pragma once

#include <memory>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "../lanes.hpp"
#include "../message_log.hpp"
#include "../settings.hpp"
#include "panservo/core/backend.hpp"
#include "panservo/core/capabilities.hpp"

namespace panservo::render {
class Renderer;
struct BasinOverlay;
}  // namespace panservo::render

namespace panservo::gui {

class SceneEditor;
struct PanelEntry;

// What a panel may ask of the window. Applied as soon as the panel's draw returns, in the
// order asked.
namespace ask {
struct Pause {
  bool on;
};
struct Step {};
struct RealTime {  // the simulation's real-time factor (clamped to [0.01, 100])
  double rtf;
};
struct Open {
  std::string path;
};
struct Save {
  std::string path;
};
struct Compare {
  bool on;
};
struct Screenshot {};
struct Quit {};
struct RecordVideo {
  bool on;
};
struct RecordTrace {
  bool on;
};
struct Seek {  // a replay's timeline to t (paused)
  double t;
};
struct ResetViews {};
struct Basin {
  bool on;
};
struct SweepPanel {
  bool on;
};
struct FreezePlots {
  bool on;
};
struct PlotsCsv {};
struct PlotsPng {};
struct Predict {};  // the predictions are out of date
}  // namespace ask

using Ask = std::variant<ask::RealTime, ask::Pause, ask::Step, ask::Open, ask::Save, ask::Compare,
                         ask::Screenshot, ask::Quit, ask::RecordVideo, ask::RecordTrace, ask::Seek,
                         ask::ResetViews, ask::Basin, ask::SweepPanel, ask::FreezePlots,
                         ask::PlotsCsv, ask::PlotsPng, ask::Predict>;

// The window's columns this frame (docs/gui.md, "Layout"): the Controls on the left, the camera
// image and the plots on the right, the task views between, never narrower than a third of the
// window. The user's widths (Settings) are kept when they fit and squeezed in proportion when
// the window is too narrow; only a width the user drags is remembered.
struct Columns {
  float left = 0, right = 0, image_h = 0;  // [ImGui units]
  bool squeezed = false;                   // narrower than the user's widths
};
Columns columns(float display_w, float display_h, const Settings& s);

// The latest state of the session, as panels read it.
struct SessionState {
  SessionState(const std::vector<LaneView>& l, const Scene& b) : lanes(l), base(b) {}
  const std::vector<LaneView>& lanes;
  const Scene& base;       // the scene as opened (the lanes derive from it)
  std::string scene_path;  // its file (empty: the built-in default scene)
  Capabilities caps;       // lane 1's back-end's (null where it has none)
  LinkStats link;          // lane 1's link now, when caps.live_link
  bool paused = false;
  bool deterministic = false, lockstep = false;  // golden images: no wall-clock readouts
  bool interactive = false;                      // a slider or the goal is being dragged
  double measured_rtf = 0;
  double frame_ms = 0;     // the median of the last 120 frames' work [ms]
  double upsilon2 = 0;     // the editor's estimate for lane 1's NF
  bool recording = false;  // the window's frames
  bool trace_recording = false;
  std::string trace_path, trace_error;
  // Other parts' state, shown in the menus.
  bool basin_on = false, sweep_open = false, plots_follow = true;
  const render::BasinOverlay* basin = nullptr;  // drawn in lane 1's task view (null: none)

  int lane_count() const { return static_cast<int>(lanes.size()); }
  bool no_robot() const { return caps.live_link && !link.link_up; }
  // A simulation (not a robot nor a recording): it has a seed and restarts.
  bool simulated() const { return !caps.live_link && !caps.timeline; }
  // Lane i's time as drawn. With no robot (lane 1's link down) the clock and the plots hold at
  // the last sample the robot sent (0 before the first), not the host's clock running on.
  double drawn_time(int lane) const;
  // No measurement yet because the camera's first frame is still in flight (sensor.latency).
  bool waiting_for_first_frame(int lane) const;
};

struct PanelContext {
  SceneEditor& editor;
  const SessionState& now;
  Columns& cols;   // a panel the user resizes moves its column
  float status_h;  // the status bar's height [ImGui units]
  float fb_scale;  // framebuffer pixels per ImGui unit
  render::Renderer& renderer;
  MessageLog& log;
  Settings& settings;                           // the user's choices, kept between sessions
  std::span<const PanelEntry* const> sections;  // the Controls window's sections that apply
  std::vector<Ask>& asks;
  void send(Ask a) const { asks.push_back(std::move(a)); }
};

class Panel {
 public:
  virtual ~Panel() = default;
  // Its keyboard shortcuts, every frame before any panel is drawn (shown or not).
  virtual void keys(PanelContext&) {}
  virtual void draw(PanelContext& c) = 0;
  // After every panel's draw: popups and windows drawn over the others.
  virtual void overlay(PanelContext&) {}
  // Into the bound framebuffer after ImGui's frame is built (the views).
  virtual void render(PanelContext&) {}
  // Its part of the line printed when the GUI exits (" | ..." fields), if any.
  virtual std::string summary() const { return {}; }
  // A computation of its own is running on other threads (a sweep, a basin map): the frame
  // loop then leaves them the cores (GuiApp::frame_period).
  virtual bool working() const { return false; }
};

// Where a panel goes: a window of its own (drawn in registration order), or a section of the
// Controls window (drawn when `applies` holds for lane 1's back-end; `under_header`: inside
// the Robot link / Trace header).
enum class Slot { window, section };

struct PanelInfo {
  const char* name;
  Slot slot;
  int order;                             // drawing order within its slot
  bool (*applies)(const Capabilities&);  // null: always
  bool under_header;
  std::unique_ptr<Panel> (*make)();
};

// A panel made from its registration.
struct PanelEntry {
  const PanelInfo* info;
  std::unique_ptr<Panel> panel;
};

// The registered panels, sorted by slot and order.
std::span<const PanelInfo> panel_registry();
bool register_panel(const PanelInfo& info);

// Registers Type (default-constructible) in its own file:
//   PANSERVO_PANEL(ControlsPanel, "controls", Slot::window, 20, nullptr, false);
#define PANSERVO_PANEL(Type, name, slot, order, applies, under_header)  \
  [[maybe_unused]] static const bool panservo_panel_registered_##Type = \
      ::panservo::gui::register_panel(                                  \
          {name, ::panservo::gui::slot, order, applies, under_header,   \
           [] { return std::unique_ptr<::panservo::gui::Panel>(std::make_unique<Type>()); }})

}  // namespace panservo::gui
