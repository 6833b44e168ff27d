// The camera's costs (docs/vision.md, "Speed"): one synthetic 640x480 frame rendered, the three
// markers detected in it by each detector, whole-frame, tracked and OpenCV aruco detection side
// by side on the textured frames of a run, the AprilTag library's whole-frame settings, and the
// vision closed loop on vision.toml and vision-textured.toml against the ideal sensor.
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "panservo/app/session.hpp"
#include "panservo/scene/scene.hpp"
#include "panservo/vision/vision.hpp"

namespace panservo {
namespace {

const std::string kScenes = std::string(PANSERVO_SOURCE_DIR) + "/assets/scenes/";
const std::string kScene = kScenes + "vision.toml";
const std::string kTextured = kScenes + "vision-textured.toml";

// The engine of a scene (with `ov`) and the render settings of its start pose.
struct Fixture {
  Scene scene;
  std::unique_ptr<vision::Engine> engine;
  vision::RenderSettings r;
  explicit Fixture(std::vector<std::string> ov, const std::string& file = kScene)
      : scene(load_scene_file(file, ov)) {
    const vision::VisionConfig& c = vision::vision_config(scene);
    engine = vision::load_engine().make(vision::engine_setup(c, scene.sim.seed));
    pose(scene.initial.z());
    r.optics_sigma = c.optics_blur;
    r.noise = c.noise;
  }
  void pose(const Vec3& z) {
    const vision::VisionConfig& c = vision::vision_config(scene);
    r.tiles = vision::tile_views(scene.sensor, c.intrinsics, c.marker_size, z);
    r.pan_px = z[2] * c.intrinsics.fx;
  }
};

// A whole frame drawn (render() keeps the settings, frame() draws it). Arg 0: vision.toml's flat
// room; 1: vision-textured.toml's (the backdrop and 2 grey levels of noise); 2: that without the
// noise.
void BM_RenderFrame(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  std::vector<std::string> ov;
  if (which == 2) ov.push_back("vision.noise=0");
  Fixture f(ov, which == 0 ? kScene : kTextured);
  std::uint64_t seed = 1;
  for (auto _ : state) {
    f.r.seed = ++seed;
    f.engine->render(f.r);
    benchmark::DoNotOptimize(f.engine->frame());
  }
}
BENCHMARK(BM_RenderFrame)->ArgName("scene")->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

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
    const vision::Detection d = f.engine->detect_whole();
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

// The poses of vision-textured.toml's run at the camera's frames (the first 10 s, where it
// moves), from a run with the ideal sensor.
std::vector<Vec3> run_poses() {
  Session run(load_scene_file(kTextured, {"sensor.kind=ideal", "sim.duration=10"}));
  std::vector<Vec3> z;
  const int every = static_cast<int>(std::lround(1.0 / 30 / run.control_dt()));
  const int ticks = static_cast<int>(std::lround(10.0 / run.control_dt()));
  for (int i = 0; i < ticks; ++i) {
    if (i % every == 0) z.push_back(run.backend().state().z());
    run.runner().step();
  }
  return z;
}

// The calling thread's CPU time [ms] (the detectors run on it: one thread each).
double thread_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Whole-frame AprilTag (all of it; and as detection searches a whole frame, the band of rows
// where the beacon can be first), tracked AprilTag and OpenCV aruco on the same textured
// 640x480 frames (vision-textured.toml's run, 10 s at the 100 Hz control ticks, a frame every
// third: 334 frames): per-frame medians [ms], their ratios, and tracking against the whole
// frame (markers lost, largest corner difference [px]). Per-frame times are the calling
// thread's CPU time (the wall_* counters: the detectors' own wall times, Detection::ms, which
// a loaded machine inflates); one iteration is the 334 frames.
void BM_TexturedSideBySide(benchmark::State& state) {
  const std::vector<Vec3> poses = run_poses();
  Fixture tag({}, kTextured), band({"vision.full_frame_every=1"}, kTextured), run({}, kTextured);
  std::unique_ptr<Fixture> aruco;
  try {
    aruco = std::make_unique<Fixture>(std::vector<std::string>{"vision.detector=aruco"}, kTextured);
  } catch (const std::exception&) {  // a build without aruco: its column is NaN
  }
  std::vector<double> whole, banded, tracked, ar, whole_wall, tracked_wall, ar_wall, frame_ms;
  int lost = 0, whole_found = 0, tracked_frames = 0, aruco_found = 0;
  int verified = 0, tracked_markers = 0;  // of the run's tracked frames
  double worst = 0;
  for (auto _ : state) {
    tag.engine->restart_tracking();
    run.engine->restart_tracking();
    for (std::size_t i = 0; i < poses.size(); ++i) {
      // As a run does it: render, then detect, which draws the windows alone when it tracks.
      run.pose(poses[i]);
      run.r.seed = i + 1;
      const double f0 = thread_ms();
      run.engine->render(run.r);
      const vision::Detection as_run = run.engine->detect();
      if (as_run.tracked) {
        frame_ms.push_back(thread_ms() - f0);
        for (int m = 0; m < 3; ++m) verified += as_run.verified[m], ++tracked_markers;
      }
      tag.pose(poses[i]);
      tag.r.seed = i + 1;
      tag.engine->render(tag.r);
      tag.engine->frame();  // drawn whole first: the times below are detection alone
      double c0 = thread_ms();
      const vision::Detection t = tag.engine->detect();
      double c1 = thread_ms();
      const vision::Detection w = tag.engine->detect_whole();
      tracked.push_back(c1 - c0);
      whole.push_back(thread_ms() - c1);
      tracked_wall.push_back(t.ms);
      whole_wall.push_back(w.ms);
      tracked_frames += t.tracked;
      band.pose(poses[i]);
      band.r.seed = i + 1;
      band.engine->render(band.r);
      band.engine->frame();
      c0 = thread_ms();
      band.engine->detect();
      banded.push_back(thread_ms() - c0);
      for (int m = 0; m < 3; ++m) {
        whole_found += w.found[m];
        if (w.found[m] && !t.found[m]) ++lost;
        if (w.found[m] && t.found[m])
          for (int k = 0; k < 4; ++k)
            worst = std::max({worst, std::abs(w.corners[m][k][0] - t.corners[m][k][0]),
                              std::abs(w.corners[m][k][1] - t.corners[m][k][1])});
      }
      if (aruco) {
        aruco->pose(poses[i]);
        aruco->r.seed = i + 1;
        aruco->engine->render(aruco->r);
        aruco->engine->frame();
        c0 = thread_ms();
        const vision::Detection a = aruco->engine->detect_whole();
        ar.push_back(thread_ms() - c0);
        ar_wall.push_back(a.ms);
        aruco_found += a.found[0] + a.found[1] + a.found[2];
      }
    }
  }
  const double mw = median(whole), mt = median(tracked), ma = median(ar), mb = median(banded);
  state.counters["whole_ms"] = mw;
  state.counters["whole_band_ms"] = mb;
  state.counters["wall_whole_ms"] = median(whole_wall);
  state.counters["wall_tracked_ms"] = median(tracked_wall);
  state.counters["wall_aruco_ms"] = median(ar_wall);
  state.counters["tracked_ms"] = mt;
  state.counters["tracked_frame_ms"] = median(frame_ms);
  state.counters["aruco_ms"] = ma;
  state.counters["aruco_over_tracked"] = ma / mt;
  state.counters["aruco_over_whole"] = ma / mw;
  state.counters["whole_over_tracked"] = mw / mt;
  state.counters["tracked_share"] = static_cast<double>(tracked_frames) / tracked.size();
  state.counters["lost_markers"] = lost;
  state.counters["corner_diff_px"] = worst;
  state.counters["tracked_frames"] = tracked_frames;
  state.counters["verified_markers"] = verified;
  state.counters["tracked_markers"] = tracked_markers;
  std::printf(
      "textured 640x480, %zu frames, CPU: median whole %.3f ms (band first %.3f), tracked "
      "%.3f ms, aruco %.3f ms; "
      "aruco/tracked %.1f, aruco/whole %.1f, whole/tracked %.1f; %.0f%% tracked; markers "
      "whole %d, aruco %d, lost by tracking %d; largest corner difference %.2g px; a tracked "
      "frame drawn (its windows) and detected %.3f ms; as a run: %d of its tracked frames' "
      "%d markers verified at the prediction\n",
      poses.size(), mw, mb, mt, ma, ma / mt, ma / mw, mw / mt,
      100.0 * tracked_frames / tracked.size(), whole_found, aruco_found, lost, worst,
      median(frame_ms), verified, tracked_markers);
}
BENCHMARK(BM_TexturedSideBySide)->Unit(benchmark::kMillisecond)->Iterations(1);

// The AprilTag library's whole-frame settings on the textured frames, the library called
// directly: quad_decimate (x10), nthreads, and a band of rows round the horizon (the beacon is
// at the camera's height; arg 2: the half-height in px, 0: the whole frame). Counts the markers
// found; the frames are those of BM_TexturedSideBySide plus, to see losses, poses with a
// marker at the edge of the field of view and frames under 8 px of motion blur.
void BM_WholeFrameSettings(benchmark::State& state) {
  Fixture f({}, kTextured);
  std::vector<Vec3> poses = run_poses();
  const SensorModel& m = f.scene.sensor;
  // The edge of the field of view: turned so that feature 3 is at y = 0.97, or 1 at -0.97.
  for (double p1 = -2; p1 <= 2; p1 += 0.5)
    for (double p2 : {-2.0, -4.0, -6.0})
      for (double edge : {0.97, -0.97}) {
        const int i = edge > 0 ? 2 : 0;
        const double bearing = std::atan2((i - 1) * m.h - p1, -p2);
        poses.emplace_back(p1, p2, -(bearing - std::atan(edge * m.tan_half_fov)));
      }
  const std::size_t sharp = poses.size();
  for (std::size_t i = 0; i < sharp; i += 5) poses.push_back(poses[i]);
  const int w = f.engine->camera().width, h = f.engine->camera().height;
  std::vector<std::vector<std::uint8_t>> frames;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    f.pose(poses[i]);
    f.r.motion_px = i >= sharp ? 8 : 0;
    f.r.seed = i + 1;
    f.engine->render(f.r);
    frames.emplace_back(f.engine->frame(), f.engine->frame() + static_cast<std::size_t>(w) * h);
  }
  apriltag_family_t* fam = tag36h11_create();
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_detector_add_family(td, fam);
  td->quad_decimate = static_cast<float>(state.range(0)) / 10;
  td->nthreads = static_cast<int>(state.range(1));
  td->qtp.min_white_black_diff = 20;
  td->refine_edges = true;
  const int band = static_cast<int>(state.range(2));
  const int y0 = band ? std::max(0, h / 2 - band) : 0, y1 = band ? std::min(h, h / 2 + band) : h;
  std::vector<double> ms, cpu;
  const auto cpu_ms = [] {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);  // the worker threads' too
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
  };
  int found = 0, found_edge = 0, found_blur = 0;
  for (auto _ : state) {
    found = found_edge = found_blur = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      image_u8_t im{w, y1 - y0, w, frames[i].data() + static_cast<std::size_t>(y0) * w};
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = cpu_ms();
      zarray_t* z = apriltag_detector_detect(td, &im);
      cpu.push_back(cpu_ms() - c0);
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      int n = 0;
      for (int k = 0; k < zarray_size(z); ++k) {
        apriltag_detection_t* det = nullptr;
        zarray_get(z, k, &det);
        n += det->id <= 2;
      }
      apriltag_detections_destroy(z);
      found += n;
      if (i >= sharp)
        found_blur += n;
      else if (i >= sharp - 54)
        found_edge += n;
    }
  }
  apriltag_detector_destroy(td);
  tag36h11_destroy(fam);
  state.counters["wall_ms"] = median(ms);
  state.counters["cpu_ms"] = median(cpu);
  state.counters["markers"] = found;
  state.counters["markers_edge"] = found_edge;
  state.counters["markers_blur"] = found_blur;
}
BENCHMARK(BM_WholeFrameSettings)
    ->ArgNames({"decimate_x10", "threads", "band"})
    ->Args({20, 1, 0})
    ->Args({15, 1, 0})
    ->Args({30, 1, 0})
    ->Args({40, 1, 0})
    ->Args({20, 2, 0})
    ->Args({20, 1, 120})
    ->Args({20, 1, 80})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// One simulated second of a vision scene's run (Box2D at 1 kHz, control at 100 Hz, the camera
// at 30 Hz rendered and detected). Real-time factor = 1 s / time per iteration. Arg 0:
// vision.toml, 1: vision-textured.toml, 2: vision-textured.toml with sensor.kind = "ideal".
void BM_VisionClosedLoopOneSecond(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  std::vector<std::string> ov;
  if (which == 2) ov.push_back("sensor.kind=ideal");
  Session run(load_scene_file(which == 0 ? kScene : kTextured, ov));
  const auto ticks = static_cast<int>(std::lround(1.0 / run.control_dt()));
  for (auto _ : state) {
    run.runner().reset(run.scene().initial);
    for (int i = 0; i < ticks; ++i) run.runner().step();
    benchmark::DoNotOptimize(run.backend().state());
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_VisionClosedLoopOneSecond)
    ->ArgName("scene")
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);

// The figure: the vision loop's speed on vision-textured.toml against the same scene with
// sensor.kind = "ideal", as simulated seconds per CPU second of the loop (this thread's CPU time,
// so that neither process start-up nor the other programs of a loaded machine count). Each
// iteration runs one simulated second of each from the start pose, in turn, so that both see
// the same load. speed_ratio = ideal CPU / vision CPU (the target: at least 0.1).
void BM_TexturedLoopAgainstIdeal(benchmark::State& state) {
  Session vision(load_scene_file(kTextured, {}));
  Session ideal(load_scene_file(kTextured, {"sensor.kind=ideal"}));
  const auto second = [](Session& run) {
    const double c0 = thread_ms();
    run.runner().reset(run.scene().initial);
    const auto ticks = static_cast<int>(std::lround(1.0 / run.control_dt()));
    for (int i = 0; i < ticks; ++i) run.runner().step();
    benchmark::DoNotOptimize(run.backend().state());
    return thread_ms() - c0;
  };
  std::vector<double> v, id;
  for (auto _ : state) {
    id.push_back(second(ideal));
    v.push_back(second(vision));
  }
  double sv = 0, si = 0;
  for (std::size_t i = 0; i < v.size(); ++i) sv += v[i], si += id[i];
  state.counters["vision_cpu_ms"] = sv / v.size();
  state.counters["ideal_cpu_ms"] = si / id.size();
  state.counters["vision_median_ms"] = median(v);
  state.counters["ideal_median_ms"] = median(id);
  state.counters["speed_ratio"] = si / sv;
  std::printf(
      "vision-textured.toml, one simulated second, CPU of the loop: vision %.2f ms (median "
      "%.2f), ideal %.3f ms (median %.3f); the vision loop's speed is %.3f of the ideal's "
      "(1/%.1f)\n",
      sv / v.size(), median(v), si / id.size(), median(id), si / sv, sv / si);
}
BENCHMARK(BM_TexturedLoopAgainstIdeal)->Unit(benchmark::kMillisecond)->Iterations(30);

}  // namespace
}  // namespace panservo

BENCHMARK_MAIN();
