// panservo render: draw a scene's run with no display (EGL, offscreen framebuffer) into a PNG
// sequence paced by simulated time, one PNG (--at), and optionally a video (docs/rendering.md).
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>

#include "command.hpp"
#include "panservo/render/frame_writer.hpp"
#include "panservo/scene/backends.hpp"
#include "progress.hpp"
#include "run_frames.hpp"
#include "scene_options.hpp"
#include "stop_signal.hpp"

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

// Bounds of what a render may ask for (docs/rendering.md): the frames it writes, the simulated
// time (sim.duration's range), the trace rows it keeps for the plots, the control ticks it runs.
constexpr double kMaxFps = 1000, kMaxTime = 1e6, kMaxFrames = 100000, kMaxRows = 1e6,
                 kMaxTicks = 1e9;

int refuse(const std::string& why) {
  std::fprintf(stderr, "panservo render: %s\n", why.c_str());
  return kExitUsage;
}

int run_render(const RenderOptions& o) {
  int w = 0, h = 0;
  if (!parse_frame_size(o.size, w, h)) {
    std::fprintf(stderr,
                 "panservo render: bad --size '%s': give WIDTHxHEIGHT in pixels, each from 64 to "
                 "8192, e.g. 1280x720\n",
                 o.size.c_str());
    return kExitUsage;
  }
  const bool single = o.at >= 0;
  const double frames_asked = single ? 1 : std::floor(o.duration * o.fps + 1e-9) + 1;
  if (frames_asked > kMaxFrames) {
    std::ostringstream os;
    os << "--duration " << o.duration << " at --fps " << o.fps << " is " << frames_asked
       << " frames: at most " << kMaxFrames;
    return refuse(os.str());
  }
  if (!o.video.empty() && !single) {
    std::string ext = std::filesystem::path(o.video).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext != ".mp4" && ext != ".avi")
      return refuse("--video " + truncated(o.video) +
                    ": the supported containers are .mp4 (mp4v) and .avi (MJPG)");
  }
  const Scene scene = o.scene.load();
  // The run to the last instant drawn: its trace is kept whole for the plots.
  const double t_end = single ? std::max(o.at, 1.0) : o.duration;
  const double rows = std::ceil(t_end / scene.sim.sample_every);
  if (rows > kMaxRows) {
    std::ostringstream os;
    os << (single ? "--at " : "--duration ") << (single ? o.at : o.duration) << " s keeps " << rows
       << " trace rows of sim.sample_every = " << scene.sim.sample_every << " s: at most "
       << kMaxRows;
    return refuse(os.str());
  }
  if (const double ticks = t_end / make_backend(scene).control_dt; ticks > kMaxTicks) {
    std::ostringstream os;
    os << (single ? "--at " : "--duration ") << (single ? o.at : o.duration) << " s is " << ticks
       << " control ticks: at most " << kMaxTicks;
    return refuse(os.str());
  }

  try {
    render::ensure_writable_dir(o.out);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "panservo render: %s\n", e.what());
    return kExitRuntime;
  }

  std::unique_ptr<RunFrames> frames;
  try {
    frames = std::make_unique<RunFrames>(
        scene, RunFrames::Options{w, h, o.view, single ? std::max(o.at, 1.0) : o.duration});
  } catch (const render::HeadlessError& e) {
    std::fprintf(stderr, "panservo render: %s\n", e.what());
    return kExitRuntime;
  }
  const render::HeadlessContext& ctx = frames->context();
  if (o.verbose)
    std::fprintf(stderr, "panservo render: GL renderer: %s | %s | EGL platform %s\n",
                 ctx.renderer().c_str(), ctx.version().c_str(), ctx.platform().c_str());

  render::FrameWriter::Options wo;
  wo.dir = o.out;
  wo.video = single ? std::string() : o.video;
  wo.fps = o.fps;
  wo.width = w;
  wo.height = h;
  render::FrameWriter writer(wo);

  const int first = single ? static_cast<int>(std::llround(o.at * o.fps)) : 0;
  const int last = single ? first : static_cast<int>(std::floor(o.duration * o.fps + 1e-9));
  const int total = last - first + 1;
  Progress progress(static_cast<std::uint64_t>(total), "frames");
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::uint8_t> rgba;
  // Ctrl-C or SIGTERM: the frame in hand is written, the PNGs and the video closed validly.
  StopSignal::install();
  int written = 0;
  for (int k = first; k <= last && !StopSignal::requested(); ++k, ++written) {
    frames->draw(single ? o.at : k / o.fps, rgba);
    writer.submit(k, std::move(rgba));
    rgba = {};
    progress.update(static_cast<std::uint64_t>(k - first + 1));
  }
  writer.close();  // every PNG and the video written whole, or an error (exit 1)
  if (StopSignal::requested()) {
    std::fprintf(stderr,
                 "panservo render: interrupted after %d frames (frame_%05d.png .. "
                 "frame_%05d.png in %s, each complete)\n",
                 written, first, first + written - 1, o.out.c_str());
    return StopSignal::exit_status();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (single) {
    std::printf("panservo render: wrote %s (%dx%d, view %s, t = %.3f s)\n",
                writer.png_path(first).c_str(), w, h, o.view.c_str(), frames->time());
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
          ->check(finite_in(0, kMaxFps, true))
          ->capture_default_str();
      sub.add_option("--duration", o->duration, "Simulated time to render [s]")
          ->type_name("T")
          ->check(finite_in(0, kMaxTime, true))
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
          ->check(finite_in(0, kMaxTime));
      sub.add_flag("--verbose", o->verbose, "Say which OpenGL renderer and EGL platform it got");
      return [o] { return run_render(*o); };
    });

}  // namespace

}  // namespace panservo
