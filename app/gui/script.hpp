// Scripted input for tests and demos: a small text file of timed input events that go
// through the same paths as a user's (Dear ImGui's mouse and keys, the sliders' setters).
//
//   # frame  command
//   10 set controller.k1 3.5          # as if the k1 slider moved to 3.5
//   20 drag goal 0 -2 0.3 -2.2 15     # press on world (0, -2), move to (0.3, -2.2) over 15 frames
//   40 drag robot 0.8 -3.5 1 -3.4 10 shift
//   60 press space                    # space, s, r, f, e, f12
//   70 open other.toml                # as File > Open or dropping the file on the window
//   80 scrub 2.5                      # a replay's timeline to t = 2.5 s
//   90 compare on                     # comparison mode on or off
//   95 record on                      # recording the trace (CSV) on or off
//   96 video on                       # recording the window's frames (PNG) on or off
//   97 drop other.toml                # a file dropped on the window
//   99 save out.toml                  # as File > Save scene as
//   100 sweep on                      # the Sweep panel shown (off: hidden)
//   101 sweep run controller.k0=1:8:3 controller.k1=0.5:4:3 starts=2 seeds=1 seed=0
//                                     # the panel's fields set to that sweep, and Run pressed
//   102 sweep cancel                  # the panel's Cancel
//   102 sweep metric settling_median  # the heatmap's metric (success_rate, lost_rate,
//                                     # settling_median, final_error, effort)
//   103 wait sweep                    # this frame waits until the sweep has finished
//   110 click cell 2 1                # the mouse clicks the heatmap's cell (axis 1 index 2,
//                                     # axis 2 index 1): hover, press, release over 3 frames
//   120 basin on                      # the task view's basin overlay on or off (as key B)
//   121 wait basin                    # this frame waits until the basin map is fresh
//   130 where goal                    # prints where the goal (or robot) is drawn, in window
//                                     # coordinates: "gui: goal at window pixel X Y"
//   140 where plots                   # prints the plots' time axis: "gui: plots at window pixel
//                                     # X0 Y width W t T0 T1"
//   150 where items                   # from now on, named widgets print where they are drawn
//                                     # and parameter tooltips their text (panels/widgets.hpp):
//                                     # "gui: item menu:File at window pixel X Y"
//   160 where scenes                  # prints File > Bundled scenes' files, one a line:
//                                     # "gui: bundled scene PATH"
//   170 view camera on                # a registered view the views panel does not lay out
//                                     # (render/views.hpp) in a window of its own (View menu)
#pragma once

#include <string>
#include <vector>

#include "panservo/core/types.hpp"

struct ImGuiIO;

namespace panservo::gui {

class GuiApp;

struct ScriptEvent {
  long frame = 0;
  std::string command;  // set, drag, press
  std::string target;   // key name, "goal"/"robot", or the parameter key
  double value = 0;
  Vec2 from = Vec2::Zero(), to = Vec2::Zero();
  int frames = 1;
  bool shift = false;
  int line = 0;
  std::vector<std::string> args;  // the rest of the line (sweep run's specs, click's cell)
};

class Script {
 public:
  // Throws std::invalid_argument (a usage error) naming file and line of a malformed event.
  static Script load(const std::string& path);
  // Feeds this frame's events into io (after the platform's NewFrame, before ImGui's).
  void apply(long frame, ImGuiIO& io, GuiApp& app, float fb_scale);
  long last_frame() const;

 private:
  std::vector<ScriptEvent> events_;
  std::string path_;
};

}  // namespace panservo::gui
