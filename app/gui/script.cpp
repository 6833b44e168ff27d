#include "script.hpp"

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "gui_app.hpp"
#include "panels/widgets.hpp"
#include "panservo/scene/locate.hpp"

namespace panservo::gui {

namespace {

int key_code(const std::string& k) {
  if (k == "space") return GLFW_KEY_SPACE;
  if (k == "s") return GLFW_KEY_S;
  if (k == "r") return GLFW_KEY_R;
  if (k == "f") return GLFW_KEY_F;
  if (k == "f12") return GLFW_KEY_F12;
  if (k == "e") return GLFW_KEY_E;
  if (k == "b") return GLFW_KEY_B;
  return -1;
}

}  // namespace

Script Script::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the script");
  Script s;
  s.path_ = path;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream is(line);
    ScriptEvent e;
    e.line = n;
    if (!(is >> e.frame)) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      throw std::invalid_argument(path + ":" + std::to_string(n) + ": expected a frame number");
    }
    is >> e.command >> e.target;
    bool ok = !is.fail() && e.frame >= 0;
    if (e.command == "set") {
      ok = ok && static_cast<bool>(is >> e.value);
    } else if (e.command == "drag") {
      ok = ok && (e.target == "goal" || e.target == "robot" || e.target == "view") &&
           static_cast<bool>(is >> e.from[0] >> e.from[1] >> e.to[0] >> e.to[1] >> e.frames) &&
           e.frames >= 1;
      std::string mod;
      if (is >> mod) e.shift = mod == "shift";
    } else if (e.command == "press") {
      ok = ok && key_code(e.target) >= 0;
    } else if (e.command == "open") {
      ok = ok && !e.target.empty();
    } else if (e.command == "scrub") {
      std::istringstream(e.target) >> e.value;
    } else if (e.command == "drop" || e.command == "save") {
      ok = ok && !e.target.empty();
    } else if (e.command == "compare" || e.command == "record" || e.command == "video" ||
               e.command == "basin") {
      ok = ok && (e.target == "on" || e.target == "off");
    } else if (e.command == "sweep") {
      for (std::string a; is >> a;) e.args.push_back(a);
      ok = ok &&
           (e.target == "on" || e.target == "off" || e.target == "cancel" ||
            (e.target == "run" && !e.args.empty()) || (e.target == "metric" && e.args.size() == 1));
      for (const std::string& a : e.args)  // starts=N, seeds=N, seed=N: whole numbers
        if (const auto eq = a.find('=');
            eq != std::string::npos && a.find(':') == std::string::npos &&
            a.find(',') == std::string::npos &&
            (a.rfind("starts=", 0) == 0 || a.rfind("seeds=", 0) == 0 || a.rfind("seed=", 0) == 0))
          ok = ok && a.size() > eq + 1 &&
               a.find_first_not_of("0123456789", eq + 1) == std::string::npos && a.size() - eq < 9;
    } else if (e.command == "where") {
      ok = ok && (e.target == "goal" || e.target == "robot" || e.target == "plots" ||
                  e.target == "items" || e.target == "scenes");
    } else if (e.command == "wait") {
      ok = ok && (e.target == "sweep" || e.target == "basin");
    } else if (e.command == "view") {  // FRAME view NAME on|off: a registered view's window
      std::string on;
      ok = ok && static_cast<bool>(is >> on) && (on == "on" || on == "off");
      e.args = {on};
    } else if (e.command == "click") {
      int ix = -1, iy = -1;
      ok = ok && e.target == "cell" && static_cast<bool>(is >> ix >> iy) && ix >= 0 && iy >= 0;
      e.args = {std::to_string(ix), std::to_string(iy)};
      e.frames = 2;
    } else {
      ok = false;
    }
    if (!ok)
      throw std::invalid_argument(path + ":" + std::to_string(n) + ": cannot read '" + line +
                                  "' (see app/gui/script.hpp for the commands)");
    s.events_.push_back(e);
  }
  return s;
}

long Script::last_frame() const {
  long last = 0;
  for (const ScriptEvent& e : events_) last = std::max(last, e.frame + e.frames + 2);
  return last;
}

void Script::apply(long frame, ImGuiIO& io, GuiApp& app, float fb_scale) {
  for (const ScriptEvent& e : events_) {
    if (e.command == "set" && frame == e.frame) {
      app.set_param(e.target, e.value);
    } else if (e.command == "open" && frame == e.frame) {
      app.open_scene(e.target);  // as File > Open and drag-and-drop do
    } else if (e.command == "scrub" && frame == e.frame) {
      app.scrub_to(e.value);  // as the replay timeline does
    } else if (e.command == "save" && frame == e.frame) {
      app.save_scene(e.target);  // as File > Save scene as does
    } else if (e.command == "drop" && frame == e.frame) {
      app.drop_files({e.target});  // as the window's drop callback does
    } else if (e.command == "video" && frame == e.frame) {
      app.set_recording(e.target == "on");  // as File > Record video frames does
    } else if (e.command == "record" && frame == e.frame) {
      app.record_trace(e.target == "on");  // as the Record the trace button does
    } else if (e.command == "compare" && frame == e.frame) {
      app.set_compare(e.target == "on");  // as View > Comparison mode does
    } else if (e.command == "view" && frame == e.frame) {
      if (!app.show_view(e.target, e.args[0] == "on"))  // as its item of the View menu
        app.log().refuse("No view " + e.target + " outside the task views, image and plots");
    } else if (e.command == "basin" && frame == e.frame) {
      app.set_basin(e.target == "on");  // as key B and View > Basin overlay do
    } else if (e.command == "where" && frame == e.frame && e.target == "items") {
      item_trace().on = true;  // the named widgets say where they are (panels/widgets.hpp)
    } else if (e.command == "where" && frame == e.frame && e.target == "scenes") {
      for (const std::string& b : bundled_scenes())  // File > Bundled scenes' list
        std::printf("gui: bundled scene %s\n", b.c_str());
      std::fflush(stdout);
    } else if (e.command == "where" && frame == e.frame && e.target == "plots") {
      // The plots' time axis in the window's coordinates: the data area's left edge, its
      // width, a row inside the top plot, and the window's times at its ends.
      double x0, w, t0, t1;
      render::plot_time_axis(app.plots_rect(), &x0, &w);
      app.plots_window(&t0, &t1);
      std::printf("gui: plots at window pixel %.0f %.0f width %.0f t %.4f %.4f\n", x0 / fb_scale,
                  (app.plots_rect().y + 80) / fb_scale, w / fb_scale, t0, t1);
      std::fflush(stdout);
    } else if (e.command == "where" && frame == e.frame) {
      // Where the goal or the robot is drawn, in the window's coordinates: for a test that
      // drives the window with real X input (xdotool).
      const LaneView& l = app.lane(0);
      const Vec2 w = e.target == "goal" ? Vec2(l.scene.nf.z_goal.head<2>())
                                        : Vec2(l.snap.current.x.p1, l.snap.current.x.p2);
      const Vec2 px = app.lane_pixel(0, w) / fb_scale;
      std::printf("gui: %s at window pixel %.0f %.0f\n", e.target.c_str(), px[0], px[1]);
      std::fflush(stdout);
    } else if (e.command == "wait" && frame == e.frame) {
      app.wait_for(e.target);
    } else if (e.command == "sweep" && frame == e.frame) {
      if (e.target == "on" || e.target == "off") app.show_sweep_panel(e.target == "on");
      if (e.target == "cancel") app.cancel_sweep();               // as the panel's Cancel
      if (e.target == "metric") app.set_sweep_metric(e.args[0]);  // as the metric combo
      if (e.target == "run") {  // the panel's fields, then its Run
        std::vector<std::string> axes;
        int starts = 0, seeds = 1, seed = 0;
        for (const std::string& a : e.args) {
          if (a.rfind("starts=", 0) == 0)
            starts = std::stoi(a.substr(7));
          else if (a.rfind("seeds=", 0) == 0)
            seeds = std::stoi(a.substr(6));
          else if (a.rfind("seed=", 0) == 0)
            seed = std::stoi(a.substr(5));
          else
            axes.push_back(a);
        }
        app.run_sweep(axes, starts, seeds, seed);
      }
    } else if (e.command == "click" && frame >= e.frame && frame <= e.frame + 2) {
      // Frame f: hover the cell's centre; f+1: press; f+2: release.
      float x = 0, y = 0;
      if (app.sweep_cell_centre(std::stoi(e.args[0]), std::stoi(e.args[1]), &x, &y))
        io.MousePos = {x, y};
      io.MouseDown[0] = frame == e.frame + 1;
    } else if (e.command == "press") {
      const int k = key_code(e.target);
      if (frame == e.frame) io.KeysDown[k] = true;
      if (frame == e.frame + 1) io.KeysDown[k] = false;
    } else if (e.command == "drag" && frame >= e.frame && frame <= e.frame + e.frames + 1) {
      // Frame f: hover the start; f+1 .. f+frames: pressed, moving from start to end; then
      // released.
      const long i = frame - e.frame;
      const double a = e.frames > 1 ? std::clamp((i - 1.0) / (e.frames - 1), 0.0, 1.0) : 1.0;
      const Vec2 w = e.from + a * (e.to - e.from);
      const Vec2 px = app.lane_pixel(0, w) / fb_scale;
      io.MousePos = {static_cast<float>(px[0]), static_cast<float>(px[1])};
      io.MouseDown[0] = i >= 1 && i <= e.frames;
      io.KeyShift = e.shift;
    }
  }
}

}  // namespace panservo::gui
