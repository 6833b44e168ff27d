// panservo vision board: the beacon (three tiles with their quiet zones at the scene's feature
// spacing, the scene's family and ids) to scale, as PNG or PDF (docs/vision.md, "The beacon").
// panservo vision frame: the camera's image at a time of the scene's run, with what detection
// found drawn on it (docs/vision.md, "The camera view").
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "panservo/app/session.hpp"
#include "panservo/core/capabilities.hpp"
#include "panservo/scene/keys.hpp"
#include "panservo/scene/section.hpp"
#include "panservo/vision/vision.hpp"
#include "scene_options.hpp"

namespace panservo {

namespace {

struct BoardOptions {
  SceneOptions scene;
  std::string out;
  double dpi = 0;  // 0: the most up to 300 that a PNG of the board allows
};

struct FrameOptions {
  SceneOptions scene;
  std::string out;
  double at = 0;
};

bool ends_with(const std::string& p, const char* e) {
  const std::string x(e);
  return p.size() > x.size() && p.compare(p.size() - x.size(), x.size(), x) == 0;
}

int run_frame(const FrameOptions& o) {
  if (!ends_with(o.out, ".png")) {
    std::fprintf(stderr, "panservo vision frame: --out %s: must end in .png\n",
                 truncated(o.out).c_str());
    return kExitUsage;
  }
  const Scene s = o.scene.load();
  if (static_cast<vision::Kind>(vision::vision_config(s).kind) == vision::Kind::ideal)
    throw SceneError(s.source +
                     ": sensor.kind = \"ideal\": no camera to show (use --set "
                     "sensor.kind=synthetic)");
  Session run(s);
  Camera* cam = run.backend().camera();
  if (!cam) throw std::runtime_error("the back-end has no camera");
  while (run.runner().time() + 1e-9 < o.at && run.runner().stats().ticks < run.total_ticks())
    run.runner().step();
  CameraFrame f;
  if (!cam->latest_frame(f)) throw std::runtime_error("the camera has captured no frame");
  vision::load_engine().write_frame(o.out, f);
  std::array<double, 3> y{};  // each found marker's y, also in a frame that is not valid
  for (int i = 0; i < 3; ++i) y[i] = f.markers[i].found ? f.markers[i].y : NAN;
  std::printf("%s: frame at t = %.3f s, %d/3 markers, %s, y = (%+.4f, %+.4f, %+.4f)\n",
              o.out.c_str(), f.t, f.found, f.valid ? "valid" : "not valid", y[0], y[1], y[2]);
  return kExitOk;
}

const Subcommand kVision(
    "vision", "The camera's beacon: print it to scale (docs/vision.md)", [](CLI::App& sub) {
      sub.require_subcommand(1);
      auto o = std::make_shared<BoardOptions>();
      CLI::App* board = sub.add_subcommand(
          "board", "Write the beacon of the scene's vision.family, ids and marker size");
      o->scene.add_to(*board, false);
      board->add_option("--out", o->out, "beacon.png or beacon.pdf (vector, to scale)")->required();
      board
          ->add_option("--dpi", o->dpi,
                       "PNG resolution [dots per inch] (default: 300, or less when the board "
                       "would exceed 30000 pixels)")
          ->check(finite_in(10, 2400));
      auto fo = std::make_shared<FrameOptions>();
      CLI::App* frame = sub.add_subcommand(
          "frame", "Write the camera's image at --at s of the scene's run, with the detections");
      fo->scene.add_to(*frame);
      frame->add_option("--out", fo->out, "frame.png")->required();
      frame->add_option("--at", fo->at, "time of the run [s]")->check(finite_in(0, 1e5));
      return std::function<int()>([o, fo, frame] {
        if (frame->parsed()) return run_frame(*fo);
        const std::string& p = o->out;
        if (!ends_with(p, ".png") && !ends_with(p, ".pdf")) {
          std::fprintf(stderr, "panservo vision board: --out %s: must end in .png or .pdf\n",
                       truncated(p).c_str());
          return kExitUsage;
        }
        // The ids and the family are checked as for a camera, whatever sensor.kind says.
        SceneOptions so = o->scene;
        if (std::find_if(so.overrides.begin(), so.overrides.end(), [](const std::string& s) {
              return s.rfind(assignment(keys::kSensorKind, ""), 0) == 0;
            }) == so.overrides.end())
          so.overrides.push_back(assignment(keys::kSensorKind, "synthetic"));
        const Scene s = so.load();
        const vision::VisionConfig& c = vision::vision_config(s);
        vision::load_engine().write_board(p, vision::engine_setup(c), c.marker_size, s.half_spacing,
                                          o->dpi);
        std::printf(
            "%s: ids %d, %d, %d of tag%s, tag squares %.3f m, centres %.3f m apart\n", p.c_str(),
            c.id1, c.id2, c.id3,
            std::string(param_info(keys::kVisionFamily).choices[static_cast<std::size_t>(c.family)])
                .c_str(),
            c.marker_size, s.half_spacing);
        return kExitOk;
      });
    });

}  // namespace

}  // namespace panservo
