// Rendering benchmarks (docs/rendering.md): the level sets after nf.eps changes, the views,
// and the headless pipeline of --view all at 1280x720 including PNG writing.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "panservo/render/frame_writer.hpp"
#include "panservo/render/headless.hpp"
#include "panservo/render/renderer.hpp"
#include "panservo/render/views.hpp"
#include "render_test_util.hpp"

namespace panservo::render {
namespace {

constexpr int kW = 1280, kH = 720;

struct Fixture {
  Renderer& renderer = testing::renderer();  // the context first
  Framebuffer fb{kW, kH};
  Snapshot snap = testing::run_to(testing::reference_scene(), 5.0);
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

// One frame into the fixture's framebuffer, finished (llvmpipe draws asynchronously).
template <class Draw>
void draw_frame(Fixture& f, Renderer& rd, Draw draw) {
  f.fb.bind();
  rd.begin_frame(kW, kH);
  draw();
  rd.end_frame();
  gl_finish();
}

constexpr Rect kFull{0, 0, kW, kH};

// The task view's options framed on the fixture's snapshot: on the whole framebuffer, or on
// the task rectangle of the "all" layout.
TaskViewOptions task_options(const Fixture& f, bool all_layout) {
  TaskViewOptions o;
  o.view = default_view(all_layout ? tile_for<TaskViewOptions>(kFull, Snapshot{}) : kFull, f.snap);
  return o;
}

// "all" drawn into the fixture's framebuffer and read back.
void draw_all_and_read(Fixture& f, const TaskViewOptions& o, std::vector<std::uint8_t>& rgba) {
  f.fb.bind();
  f.renderer.begin_frame(kW, kH);
  draw_all(f.renderer, kFull, f.snap, ViewOptions(o));
  f.renderer.end_frame();
  f.fb.read_rgba(rgba);
}

// Benchmarks with one argument, "interactive": 0 and 1.
void interactive_arg(benchmark::internal::Benchmark* b) {
  b->ArgName("interactive")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
}

void count_fps(benchmark::State& state) {
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Frames of the fixture's snapshot changed by move(s, i) before frame i and drawn by
// draw_one(rd, s, o), the task view interactive when the benchmark's first argument is 1;
// `all`: framed on the "all" layout's task rectangle.
template <class Move, class Draw>
void moving_frames(benchmark::State& state, bool all, TaskViewOptions o, Move move, Draw draw_one) {
  Fixture& f = fixture();
  o.view = task_options(f, all).view;
  o.interactive = state.range(0) != 0;
  Snapshot s = f.snap;
  int i = 0;
  for (auto _ : state) {
    move(s, i++);
    draw_frame(f, f.renderer, [&] { draw_one(f.renderer, s, o); });
  }
  count_fps(state);
}

void draw_task(Renderer& rd, const Snapshot& s, const TaskViewOptions& o) {
  draw(rd, kFull, s, o);
}

// Task view at 1280x720 with nf.eps changing every frame (the GUI's eps slider), glFinish
// waiting for the rasteriser. Arg 0: the level sets re-evaluated at every pixel; arg 1:
// TaskViewOptions::interactive (phi every 3 px, bilinear). Second argument: 1 draws only
// the level sets and markers (no labels, axes, wedge, trajectory), 0 the whole task view.
void BM_LevelSetsAfterEpsChange(benchmark::State& state) {
  TaskViewOptions o;
  if (state.range(1) != 0) o.labels = o.axes = o.fov = o.trajectory = false;
  moving_frames(
      state, false, o, [](Snapshot& s, int i) { s.nf.eps = 0.05 + 0.001 * (i % 100); }, draw_task);
}
BENCHMARK(BM_LevelSetsAfterEpsChange)
    ->ArgNames({"interactive", "layer_only"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The same with the goal moving every frame (a goal drag), interactive or not.
void BM_LevelSetsAfterGoalMove(benchmark::State& state) {
  const double x0 = fixture().snap.nf.z_goal[0];
  moving_frames(
      state, false, {}, [x0](Snapshot& s, int i) { s.nf.z_goal[0] = x0 + 0.002 * (i % 100); },
      draw_task);
}
BENCHMARK(BM_LevelSetsAfterGoalMove)->Apply(interactive_arg);

// The task view redrawn with nothing changed: the level sets come from the cache (a blit);
// the rest is the markers, wedge, trajectory, labels and axes.
void BM_TaskViewUnchanged(benchmark::State& state) {
  Fixture& f = fixture();
  Renderer& rd = f.renderer;
  const Rect full = kFull;
  TaskViewOptions o = task_options(f, false);
  for (auto _ : state) {
    draw_frame(f, rd, [&] { draw(rd, full, f.snap, o); });
  }
}
BENCHMARK(BM_TaskViewUnchanged)->Unit(benchmark::kMillisecond)->UseRealTime();

// A GUI-like frame: all three views at 1280x720 with eps changing every frame, interactive or
// not (no read-back).
void BM_AllViewsAfterEpsChange(benchmark::State& state) {
  moving_frames(
      state, true, {}, [](Snapshot& s, int i) { s.nf.eps = 0.05 + 0.001 * (i % 100); },
      [](Renderer& rd, const Snapshot& s, const TaskViewOptions& o) {
        draw_all(rd, kFull, s, ViewOptions(o));
      });
}
BENCHMARK(BM_AllViewsAfterEpsChange)->Apply(interactive_arg);

// --view all drawn and read back (no PNG).
void BM_AllViewsDrawAndRead(benchmark::State& state) {
  Fixture& f = fixture();
  TaskViewOptions o = task_options(f, true);
  std::vector<std::uint8_t> rgba;
  for (auto _ : state) {
    draw_all_and_read(f, o, rgba);
    benchmark::DoNotOptimize(rgba.data());
  }
}
BENCHMARK(BM_AllViewsDrawAndRead)->Unit(benchmark::kMillisecond)->UseRealTime();

// A 640x480 grey image through the renderer (a new texture upload each frame, one quad, the
// camera view's outlines) and read back: the least a GL-drawn synthetic camera frame would cost,
// against the vision plugin's OpenCV renderer (docs/vision.md, "Rendering").
void BM_CameraImageDrawAndRead(benchmark::State& state) {
  constexpr int w = 640, h = 480;
  Renderer& rd = testing::renderer();
  Framebuffer fb(w, h);
  auto frame = std::make_shared<CameraFrame>();
  frame->width = w;
  frame->height = h;
  frame->pixels.resize(std::size_t{w} * h);
  for (std::size_t i = 0; i < frame->pixels.size(); ++i)
    frame->pixels[i] = static_cast<std::uint8_t>((i * 2654435761u) >> 24);
  Snapshot snap = fixture().snap;
  std::vector<std::uint8_t> rgba;
  for (auto _ : state) {
    ++frame->index;  // a new image: uploaded again
    snap.camera = frame;
    fb.bind();
    rd.begin_frame(w, h);
    view_named("camera").draw(rd, Rect{0, 0, w, h}, snap, ViewOptions{});
    rd.end_frame();
    fb.read_rgba(rgba);
    benchmark::DoNotOptimize(rgba.data());
  }
}
BENCHMARK(BM_CameraImageDrawAndRead)->Unit(benchmark::kMillisecond)->UseRealTime();

// One 1280x720 PNG as the headless mode writes it (libspng, no filter, level 1).
void BM_PngEncode(benchmark::State& state) {
  Fixture& f = fixture();
  TaskViewOptions o = task_options(f, true);
  std::vector<std::uint8_t> rgba;
  draw_all_and_read(f, o, rgba);
  const auto path = (std::filesystem::temp_directory_path() / "panservo_bench.png").string();
  for (auto _ : state) write_png_rgb(path, rgba.data(), kW, kH);
  std::filesystem::remove(path);
}
BENCHMARK(BM_PngEncode)->Unit(benchmark::kMillisecond)->UseRealTime();

// The headless pipeline: draw, read back, PNG on worker threads; frames per second sustained.
void BM_HeadlessAllWithPng(benchmark::State& state) {
  Fixture& f = fixture();
  TaskViewOptions o = task_options(f, true);
  const auto dir = std::filesystem::temp_directory_path() / "panservo_bench_frames";
  std::filesystem::create_directories(dir);
  FrameWriter::Options wo;
  wo.dir = dir.string();
  wo.width = kW;
  wo.height = kH;
  FrameWriter writer(wo);
  int k = 0;
  std::vector<std::uint8_t> rgba;
  for (auto _ : state) {
    draw_all_and_read(f, o, rgba);
    writer.submit(k++ % 32, std::move(rgba));
    rgba = {};
  }
  writer.finish();
  count_fps(state);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_HeadlessAllWithPng)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

}  // namespace
}  // namespace panservo::render

BENCHMARK_MAIN();
