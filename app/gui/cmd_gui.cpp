// panservo gui: tune the gains against a live simulation (GLFW window, or --headless through
// EGL for tests and golden images).
#include <GLFW/glfw3.h>  // the GL declarations (glReadPixels)
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <memory>
#include <optional>
#include <utility>

#include "../command.hpp"
#include "../scene_options.hpp"
#include "gui_app.hpp"
#include "panservo/render/frame_writer.hpp"
#include "script.hpp"
#include "window.hpp"

namespace panservo::gui {

namespace {

struct Options {
  SceneOptions scene;
  std::string robot;
  long frames = 0;  // 0: until the window closes
  std::string screenshot;
  bool headless = false;
  std::string size = "1600x900";  // offscreen; a window without --size fits the screen
  bool size_given = false;
  std::string script;
  std::string dump_ghost;
  bool lockstep = false;
  bool deterministic = false;
  bool paused = false;
};

std::string window_title(const std::string& scene_path) {
  return "panservo: " + (scene_path.empty() ? std::string("default scene") : scene_path);
}

// Pixels of the bound read framebuffer, top row first.
std::vector<std::uint8_t> read_window(int w, int h) {
  std::vector<std::uint8_t> px(static_cast<std::size_t>(w) * h * 4), flipped(px.size());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
  const std::size_t row = static_cast<std::size_t>(w) * 4;
  for (int y = 0; y < h; ++y)
    std::copy_n(px.data() + (h - 1 - y) * row, row, flipped.data() + y * row);
  return flipped;
}

std::string stamp() {
  char buf[32];
  const std::time_t t = std::time(nullptr);
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::localtime(&t));
  return buf;
}

// The per-frame work shared by the window and the headless path.
class Loop {
 public:
  Loop(const Options& o, GuiApp& app, std::optional<Script>& script)
      : o_(o), app_(app), script_(script) {}

  void before_frame(long frame, float fb_scale) {
    if (script_) script_->apply(frame, ImGui::GetIO(), app_, fb_scale);
  }
  // After the views are drawn, before ImGui's windows: the plots' export, without the
  // buttons or windows over them.
  void after_views(int fb_w, int fb_h) {
    if (render::Rect r; app_.plots_png_requested(&r)) {  // the plots' pixels of this frame
      const int x0 = std::clamp(static_cast<int>(std::lround(r.x)), 0, fb_w - 1);
      const int y0 = std::clamp(static_cast<int>(std::lround(r.y)), 0, fb_h - 1);
      const int w = std::clamp(static_cast<int>(std::lround(r.w)), 1, fb_w - x0);
      const int h = std::clamp(static_cast<int>(std::lround(r.h)), 1, fb_h - y0);
      const std::vector<std::uint8_t> all = read_window(fb_w, fb_h);
      std::vector<std::uint8_t> px(static_cast<std::size_t>(w) * h * 4);
      for (int y = 0; y < h; ++y)
        std::copy_n(all.data() + (static_cast<std::size_t>(y0 + y) * fb_w + x0) * 4,
                    static_cast<std::size_t>(w) * 4,
                    px.data() + static_cast<std::size_t>(y) * w * 4);
      const std::string path =
          "panservo-plots-" + stamp() + "-" + std::to_string(shots_++) + ".png";
      render::write_png_rgb(path, px.data(), w, h);
      app_.log().notify(Level::done, "plots PNG " + path + ": " + std::to_string(w) + "x" +
                                         std::to_string(h) + " pixels");
    }
  }
  // After the frame is drawn into the bound framebuffer: captures.
  void after_frame(int fb_w, int fb_h, bool last) {
    if (app_.screenshot_requested()) {
      const std::string path =
          "panservo-screenshot-" + stamp() + "-" + std::to_string(shots_++) + ".png";
      render::write_png_rgb(path, read_window(fb_w, fb_h).data(), fb_w, fb_h);
      app_.log().notify(Level::done, "screenshot " + path);
    }
    if (app_.recording() && !writer_) {
      render::FrameWriter::Options fo;
      fo.dir = "panservo-recording-" + stamp();
      fo.width = fb_w;
      fo.height = fb_h;
      render::ensure_writable_dir(fo.dir);
      writer_ = std::make_unique<render::FrameWriter>(fo);
      rec_frame_ = 0;
      app_.log().notify(Level::done, "recording into " + fo.dir + "/");
    }
    if (writer_ && (!app_.recording() || last)) {
      writer_->finish();
      writer_.reset();
    } else if (writer_) {
      if (fb_w == writer_size_w_ || rec_frame_ == 0) {
        writer_size_w_ = fb_w;
        writer_->submit(rec_frame_++, read_window(fb_w, fb_h));
      }
    }
    if (last && !o_.screenshot.empty()) {
      render::write_png_rgb(o_.screenshot, read_window(fb_w, fb_h).data(), fb_w, fb_h);
    }
  }

 private:
  const Options& o_;
  GuiApp& app_;
  std::optional<Script>& script_;
  std::unique_ptr<render::FrameWriter> writer_;
  int rec_frame_ = 0, shots_ = 0, writer_size_w_ = 0;
};

bool parse_size(const std::string& s, int* w, int* h) {
  return std::sscanf(s.c_str(), "%dx%d", w, h) == 2 && *w >= 320 && *h >= 240 && *w <= 8192 &&
         *h <= 8192;
}

int run_gui(const Options& o) {
  const auto launched = std::chrono::steady_clock::now();
  int w, h;
  if (!parse_size(o.size, &w, &h)) {
    std::fprintf(stderr, "panservo gui: --size %s: expected WIDTHxHEIGHT, 320x240 to 8192x8192\n",
                 o.size.c_str());
    return kExitUsage;
  }
  const Scene scene = o.scene.load();
  std::optional<Script> script;
  if (!o.script.empty()) script = Script::load(o.script);
  const long frames = o.frames > 0 ? o.frames : 0;

  const std::string cfg_dir = config_dir();
  Settings settings = load_settings(cfg_dir);
  settings.compare = false;  // comparison mode is chosen per session, never carried over
  const std::string ini = cfg_dir + "/imgui.ini";
  GuiOptions go;
  go.scene_path = o.scene.path;
  go.robot = o.robot;
  go.lockstep = o.lockstep || o.headless;
  go.deterministic = o.deterministic;
  go.paused = o.paused;

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = ini.c_str();
  ImGui::StyleColorsDark();

  std::unique_ptr<Window> win;
  try {
    if (o.headless) {
      win = open_headless_window(w, h);
    } else {
      // --size as asked; else the last size, never larger than the screen's work area.
      win = open_glfw_window(o.size_given ? w : settings.window_w,
                             o.size_given ? h : settings.window_h, !o.size_given,
                             window_title(o.scene.path), !o.lockstep);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "panservo gui: %s\n", e.what());
    ImGui::DestroyContext();
    return kExitRuntime;
  }
  ImGui_ImplOpenGL3_Init("#version 330");
  {
    GuiApp app(scene, go, settings);
    Loop loop(o, app, script);
    // Offscreen, a run without --frames is 60 frames (one simulated second at rtf 1).
    const long n = frames > 0 ? frames : (win->offscreen() ? 60 : 0);
    std::vector<std::string> dropped;
    std::string titled = o.scene.path;  // the scene the title names
    for (long f = 1; !win->should_close() && !app.quit_requested(); ++f) {
      if (app.scene_path() != titled)  // after File > Open or a drop
        win->set_title(window_title(titled = app.scene_path()));
      win->poll(dropped);
      app.drop_files(std::exchange(dropped, {}));
      if (go.lockstep) app.sim().advance_blocking(settings.rtf / 60.0);
      const Window::Size sz = win->size();
      const auto t0 = std::chrono::steady_clock::now();
      ImGui_ImplOpenGL3_NewFrame();
      win->new_frame();
      loop.before_frame(f, sz.scale);
      ImGui::NewFrame();
      app.build(sz.scale);
      // From this frame's input: an item held or a button down draws at full rate.
      const double period = win->offscreen() || go.lockstep ? 0.0 : app.frame_period();
      ImGui::Render();
      win->bind();
      app.draw_views(sz.w, sz.h);
      loop.after_views(sz.w, sz.h);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      glFinish();
      app.frame_time(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      const bool last = n > 0 && f >= n;
      loop.after_frame(sz.w, sz.h, last);
      win->present();
      if (const double left =
              period - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          left > 0)
        win->wait(left);  // an input event ends it: the next frame reads it at once
      if (f == 1 && !win->offscreen())
        std::printf(
            "gui: first frame %.0f ms after launch\n",
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - launched)
                .count());
      if (f == 1) std::fflush(stdout);  // a test driving the window waits for this line
      if (last) break;
    }
    if (const Window::Size ws = win->window_size(); ws.w > 0) {
      settings.window_w = ws.w;
      settings.window_h = ws.h;
    }
    if (!o.dump_ghost.empty()) app.dump_ghost(o.dump_ghost);
    std::printf("%s\n", app.summary().c_str());
  }
  ImGui_ImplOpenGL3_Shutdown();
  win.reset();
  ImGui::SaveIniSettingsToDisk(ini.c_str());
  ImGui::DestroyContext();
  save_settings(cfg_dir, settings);
  return kExitOk;
}

const Subcommand gui_command(
    "gui", "Tune the gains against a live simulation in a window (GLFW + Dear ImGui)",
    [](CLI::App& sub) {
      auto o = std::make_shared<Options>();
      o->scene.add_to(sub);
      sub.add_option("--robot", o->robot, "Robot back-end instead of the scene's sim.plant")
          ->type_name("NAME[:ARG]");
      sub.add_option("--frames", o->frames, "Run this many frames, then exit (0: until closed)")
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--screenshot", o->screenshot, "Write the last frame as PNG at exit")
          ->type_name("OUT.png");
      sub.add_flag("--headless", o->headless,
                   "Draw the whole GUI offscreen through EGL (no display); implies --lockstep");
      sub.add_option("--size", o->size,
                     "Window or offscreen size (a window: default the last one, within the "
                     "screen's work area; offscreen 1600x900)")
          ->type_name("WxH")
          ->each([o](const std::string&) { o->size_given = true; });
      sub.add_option("--script", o->script, "Feed timed input events (app/gui/script.hpp)")
          ->check(CLI::ExistingFile);
      sub.add_option("--dump-ghost", o->dump_ghost,
                     "At exit write the predicted trajectory from the start as a trace CSV")
          ->type_name("OUT.csv");
      sub.add_flag("--lockstep", o->lockstep,
                   "Advance the simulation by rtf/60 s per frame instead of by the wall clock");
      sub.add_flag("--paused", o->paused, "Start paused (Space runs)");
      sub.add_flag("--deterministic", o->deterministic,
                   "Hide wall-clock readouts (frame rate, measured real-time factor)");
      return [o] { return run_gui(*o); };
    });

}  // namespace

}  // namespace panservo::gui
