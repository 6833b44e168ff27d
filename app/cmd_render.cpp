// panservo render: draw a scene's run with no display (EGL, offscreen framebuffer) into a PNG
// sequence paced by simulated time, one PNG (--at), and optionally a video (docs/rendering.md).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <regex>
#include <string>

#include "command.hpp"
#include "panservo/app/session.hpp"
#include "panservo/core/plant.hpp"
#include "panservo/render/frame_writer.hpp"
#include "panservo/render/headless.hpp"
#include "panservo/render/renderer.hpp"
#include "panservo/render/views.hpp"
#include "scene_options.hpp"

namespace panservo {

namespace {

struct RenderOptions {
  SceneOptions scene;
  std::string out = "panservo-frames";
  double fps = 30;
  double duration = 5;
  std::string size = "1280x720";
  std::string view = "all";
  std::string video;
  double at = -1;
  bool verbose = false;
};

// Progress on stderr: a bar with the frame count and the time left, redrawn in place on a
// terminal, a line every tenth of the way otherwise.
class Progress {
 public:
  explicit Progress(int total) : total_(total), tty_(isatty(STDERR_FILENO) != 0) {}
  void update(int done) {
    const auto now = std::chrono::steady_clock::now();
    const double el = std::chrono::duration<double>(now - start_).count();
    const bool last = done == total_;
    if (tty_) {
      if (!last && now - shown_ < std::chrono::milliseconds(100)) return;
    } else {
      const int tenth = total_ >= 10 ? done * 10 / total_ : done;
      if (!last && tenth == last_tenth_) return;
      last_tenth_ = tenth;
    }
    shown_ = now;
    const double rate = el > 0 ? done / el : 0;
    const double eta = rate > 0 ? (total_ - done) / rate : 0;
    constexpr int kWidth = 30;
    const int fill = total_ > 0 ? done * kWidth / total_ : kWidth;
    std::string bar(static_cast<std::size_t>(fill), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "%s[%s] %d/%d frames  %.1f fps  ETA %.1f s%s", tty_ ? "\r" : "",
                 bar.c_str(), done, total_, rate, eta, tty_ ? (last ? "\n" : "") : "\n");
    std::fflush(stderr);
  }

 private:
  int total_;
  bool tty_;
  int last_tenth_ = -1;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), shown_{};
};

bool parse_size(const std::string& s, int& w, int& h) {
  static const std::regex re(R"(^\s*(\d{1,5})\s*[xX]\s*(\d{1,5})\s*$)");
  std::smatch m;
  if (!std::regex_match(s, m, re)) return false;
  w = std::stoi(m[1]);
  h = std::stoi(m[2]);
  return true;
}

// --view: a registered view (render/views.hpp) or "all".
std::string view_help() {
  std::string s = "What to draw:";
  for (const render::View* v : render::views())
    s += "\n  " + std::string(v->name()) + ": " + std::string(v->description());
  return s + "\n  all: the three tiled";
}

CLI::Validator view_check() {
  std::string choices;
  for (const render::View* v : render::views()) choices += std::string(v->name()) + ",";
  choices += "all";
  return CLI::Validator(
      [](std::string& name) {
        if (name == "all" || render::find_view(name)) return std::string();
        return "unknown view '" + name + "': the known views are " + render::view_names() +
               ", or all (the three tiled)";
      },
      "{" + choices + "}");
}

int run_render(const RenderOptions& o) {
  constexpr int kMinSide = 64, kMaxSide = 8192;
  int w = 0, h = 0;
  if (!parse_size(o.size, w, h) || w < kMinSide || h < kMinSide || w > kMaxSide || h > kMaxSide) {
    std::fprintf(stderr,
                 "panservo render: bad --size '%s': give WIDTHxHEIGHT in pixels, each from %d to "
                 "%d, e.g. 1280x720\n",
                 o.size.c_str(), kMinSide, kMaxSide);
    return kExitUsage;
  }
  const bool single = o.at >= 0;
  const Scene scene = o.scene.load();
  const double t_last = single ? o.at : o.duration;

  try {
    render::ensure_writable_dir(o.out);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "panservo render: %s\n", e.what());
    return kExitRuntime;
  }

  std::unique_ptr<render::HeadlessContext> ctx;
  try {
    ctx = std::make_unique<render::HeadlessContext>();
  } catch (const render::HeadlessError& e) {
    std::fprintf(stderr, "panservo render: %s\n", e.what());
    return kExitRuntime;
  }
  if (o.verbose)
    std::fprintf(stderr, "panservo render: GL renderer: %s | %s | EGL platform %s\n",
                 ctx->renderer().c_str(), ctx->version().c_str(), ctx->platform().c_str());

  render::Framebuffer fb(w, h);
  render::Renderer renderer;
  render::FrameWriter::Options wo;
  wo.dir = o.out;
  wo.video = single ? std::string() : o.video;
  wo.fps = o.fps;
  wo.width = w;
  wo.height = h;
  render::FrameWriter writer(wo);

  Session session(scene);
  Runner& runner = session.runner();
  Trace trace(static_cast<std::size_t>(std::ceil(t_last / scene.sim.sample_every)) + 16);
  runner.add_sink(&trace);

  render::Snapshot snap = render::snapshot_of(scene, session.backend(), session.controller());
  snap.t_end = single ? std::max(o.at, 1.0) : o.duration;
  // One registered view, or all three in layout_all.
  const render::View* view = o.view == "all" ? nullptr : &render::view_named(o.view);
  const render::Rect full{0, 0, static_cast<double>(w), static_cast<double>(h)};
  const render::Rect task_rect = view ? full : render::layout_all(full).task;
  render::ViewOptions vo;
  vo.task.view = render::default_view(task_rect, snap);

  const int first = single ? static_cast<int>(std::llround(o.at * o.fps)) : 0;
  const int last = single ? first : static_cast<int>(std::floor(o.duration * o.fps + 1e-9));
  const int total = last - first + 1;
  Progress progress(total);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::uint8_t> rgba;
  for (int k = first; k <= last; ++k) {
    const double t_k = single ? o.at : k / o.fps;
    while (runner.time() < t_k - 1e-9) runner.step();
    render::copy_trace(trace, snap);
    // The instant drawn is the plant's state now, with the controller's view of it.
    render::capture_current(session.backend(), session.controller(), snap);

    fb.bind();
    renderer.begin_frame(w, h);
    if (view)
      view->draw(renderer, full, snap, vo);
    else
      renderer.draw_all(full, snap, vo.task, vo.image, vo.plots);
    renderer.end_frame();
    fb.read_rgba(rgba);
    writer.submit(k, std::move(rgba));
    rgba = {};
    progress.update(k - first + 1);
  }
  writer.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (single) {
    std::printf("panservo render: wrote %s (%dx%d, view %s, t = %.3f s)\n",
                writer.png_path(first).c_str(), w, h, o.view.c_str(), runner.time());
  } else {
    std::printf(
        "panservo render: wrote %d frames (%dx%d, view %s, %.3g s of sim at %g fps) to %s "
        "(frame_%05d.png .. frame_%05d.png) in %.2f s, %.1f frames/s\n",
        total, w, h, o.view.c_str(), o.duration, o.fps, o.out.c_str(), first, last, wall,
        wall > 0 ? total / wall : 0.0);
    if (!o.video.empty()) std::printf("panservo render: video %s\n", o.video.c_str());
  }
  return kExitOk;
}

const Subcommand render_command(
    "render",
    "Render a scene's run with no display (EGL) into DIR/frame_00000.png, ... paced by "
    "simulated time, or one image with --at; optionally a video",
    [](CLI::App& sub) {
      auto o = std::make_shared<RenderOptions>();
      o->scene.add_to(sub);
      sub.add_option("--out", o->out, "Folder for the PNG frames (made when missing)")
          ->type_name("DIR")
          ->capture_default_str();
      sub.add_option("--fps", o->fps, "Frames per second of simulated time")
          ->check(CLI::PositiveNumber)
          ->capture_default_str();
      sub.add_option("--duration", o->duration, "Simulated time to render [s]")
          ->type_name("T")
          ->check(CLI::PositiveNumber)
          ->capture_default_str();
      sub.add_option("--size", o->size, "Image size in pixels")
          ->type_name("WxH")
          ->capture_default_str();
      sub.add_option("--view", o->view, view_help())
          ->type_name("NAME")
          ->check(view_check())
          ->capture_default_str();
      sub.add_option("--video", o->video, "Also write a video (.mp4: mp4v, .avi: MJPG)")
          ->type_name("OUT.mp4");
      sub.add_option("--at", o->at, "Render one image at simulated time T [s] instead")
          ->type_name("T")
          ->check(CLI::NonNegativeNumber);
      sub.add_flag("--verbose", o->verbose, "Say which OpenGL renderer and EGL platform it got");
      return [o] { return run_render(*o); };
    });

}  // namespace

}  // namespace panservo
