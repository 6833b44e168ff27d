// panservo render: draw a scene's run with no display (EGL, offscreen framebuffer) into a PNG
// sequence paced by simulated time, one PNG (--at), and optionally a video (docs/rendering.md).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "panservo/render/frame_writer.hpp"
#include "progress.hpp"
#include "run_frames.hpp"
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
  const Scene scene = o.scene.load();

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
  for (int k = first; k <= last; ++k) {
    frames->draw(single ? o.at : k / o.fps, rgba);
    writer.submit(k, std::move(rgba));
    rgba = {};
    progress.update(static_cast<std::uint64_t>(k - first + 1));
  }
  writer.finish();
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
