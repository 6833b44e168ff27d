// Where the GUI draws: a GLFW window, or an offscreen EGL framebuffer (--headless). One frame
// loop (cmd_gui.cpp) drives either through this interface.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace panservo::gui {

class Window {
 public:
  virtual ~Window() = default;

  // The framebuffer's size in pixels and its scale over window coordinates.
  struct Size {
    int w = 0, h = 0;
    float scale = 1;
  };

  virtual bool should_close() const = 0;
  // Input events since the last frame; files dropped on the window are added to `dropped`.
  virtual void poll(std::vector<std::string>& dropped) = 0;
  virtual Size size() const = 0;
  // Dear ImGui's platform frame (after ImGui_ImplOpenGL3_NewFrame).
  virtual void new_frame() = 0;
  // Binds the framebuffer to draw into (and read back from).
  virtual void bind() = 0;
  // Shows the frame drawn.
  virtual void present() = 0;
  // Waits up to `seconds` or until an input event arrives (kept for the next poll).
  virtual void wait(double /*seconds*/) {}
  // The window's title (the scene shown); offscreen: nothing.
  virtual void set_title(const std::string& /*title*/) {}
  // The window's size now, to remember for the next launch (0: nothing to remember).
  virtual Size window_size() const { return {}; }
  // A window paces frames by the display; offscreen frames are 1/60 s of simulated time each.
  virtual bool offscreen() const = 0;
};

// Opens a window of w x h (OpenGL 3.3 core) with Dear ImGui's GLFW back-end; throws
// std::runtime_error with a message when there is no display or no such context. With
// `fit_screen`, a size of 0 (none saved) is the primary monitor's work area, and a larger one
// is cut to it (it prints `gui: window WxH, work area WxH`).
std::unique_ptr<Window> open_glfw_window(int w, int h, bool fit_screen, const std::string& title,
                                         bool vsync);

// The window size to open with: w x h cut to the work area `aw` x `ah` (what a window
// manager's panels leave), the work area itself when w or h is 0; as asked when the work area
// is unknown (aw or ah 0), 1280x720 when that is 0 too.
std::pair<int, int> fit_window_size(int w, int h, int aw, int ah);
// An offscreen w x h framebuffer in a headless EGL context.
std::unique_ptr<Window> open_headless_window(int w, int h);

}  // namespace panservo::gui
