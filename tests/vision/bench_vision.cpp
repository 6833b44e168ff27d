// The camera's costs (docs/vision.md, "Speed"): one synthetic 640x480 frame rendered, the three
// markers detected in it by each detector, and the vision closed loop on vision.toml.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "panservo/app/session.hpp"
#include "panservo/scene/scene.hpp"
#include "panservo/vision/vision.hpp"

namespace panservo {
namespace {

const std::string kScene = std::string(PANSERVO_SOURCE_DIR) + "/assets/scenes/vision.toml";

// The engine of vision.toml (with `ov`) and the render settings of its start pose.
struct Fixture {
  Scene scene;
  std::unique_ptr<vision::Engine> engine;
  vision::RenderSettings r;
  explicit Fixture(std::vector<std::string> ov) : scene(load_scene_file(kScene, ov)) {
    const vision::VisionConfig& c = vision::vision_config(scene);
    engine = vision::load_engine().make(vision::engine_setup(c));
    r.tiles = vision::tile_views(scene.sensor, c.intrinsics, c.marker_size, scene.initial.z());
    r.optics_sigma = c.optics_blur;
  }
};

void BM_RenderFrame(benchmark::State& state) {
  Fixture f({});
  for (auto _ : state) {
    f.engine->render(f.r);
    benchmark::DoNotOptimize(f.engine->frame());
  }
}
BENCHMARK(BM_RenderFrame)->Unit(benchmark::kMillisecond);

void detect(benchmark::State& state, const char* detector, double blur) {
  std::unique_ptr<Fixture> fx;
  try {
    fx = std::make_unique<Fixture>(
        std::vector<std::string>{"vision.detector=" + std::string(detector)});
  } catch (const std::exception& e) {  // aruco, in a build without it
    state.SkipWithError(e.what());
    return;
  }
  Fixture& f = *fx;
  f.r.optics_sigma = blur;
  f.engine->render(f.r);
  int found = 0;
  for (auto _ : state) {
    const vision::Detection d = f.engine->detect();
    found = d.found[0] + d.found[1] + d.found[2];
    benchmark::DoNotOptimize(d);
  }
  if (found != 3) state.SkipWithError("not all three markers found");
}
void BM_DetectAruco(benchmark::State& s) {
  detect(s, "aruco", 0.8);
}
void BM_DetectAprilTag(benchmark::State& s) {
  detect(s, "apriltag", 0.8);
}
void BM_DetectArucoSharp(benchmark::State& s) {
  detect(s, "aruco", 0);
}
void BM_DetectAprilTagSharp(benchmark::State& s) {
  detect(s, "apriltag", 0);
}
BENCHMARK(BM_DetectAruco)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectAprilTag)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectArucoSharp)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectAprilTagSharp)->Unit(benchmark::kMillisecond);

// One simulated second of vision.toml's run (Box2D at 1 kHz, control at 100 Hz, the camera at
// 30 Hz rendered and detected). Real-time factor = 1 s / time per iteration.
void BM_VisionClosedLoopOneSecond(benchmark::State& state) {
  Session run(load_scene_file(kScene));
  const auto ticks = static_cast<int>(std::lround(1.0 / run.control_dt()));
  for (auto _ : state) {
    run.runner().reset(run.scene().initial);
    for (int i = 0; i < ticks; ++i) run.runner().step();
    benchmark::DoNotOptimize(run.backend().state());
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_VisionClosedLoopOneSecond)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace panservo

BENCHMARK_MAIN();
