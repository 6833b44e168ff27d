// Rendering benchmarks (docs/rendering.md): the level sets after nf.eps changes, the views,
// and the headless pipeline of --view all at 1280x720 including PNG writing.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "panservo/render/frame_writer.hpp"
#include "panservo/render/headless.hpp"
#include "panservo/render/renderer.hpp"
#include "render_test_util.hpp"

namespace panservo::render {
namespace {

constexpr int kW = 1280, kH = 720;

struct Fixture {
  Renderer& renderer = testing::renderer();  // the context first
  Framebuffer fb{kW, kH};
  Snapshot snap = testing::run_to(testing::default_scene(), 5.0);
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

// Task view at 1280x720 with nf.eps changing every frame (the GUI's eps slider): the level
// sets are re-evaluated per pixel; glFinish waits for the rasteriser.
void BM_LevelSetsAfterEpsChange(benchmark::State& state) {
  Fixture& f = fixture();
  Renderer& rd = testing::renderer();
  const Rect full{0, 0, kW, kH};
  TaskViewOptions o;
  o.view = default_view(full, f.snap);
  Snapshot s = f.snap;
  int i = 0;
  for (auto _ : state) {
    s.nf.eps = 0.05 + 0.001 * (i++ % 100);
    f.fb.bind();
    rd.begin_frame(kW, kH);
    rd.draw_task(full, s, o);
    rd.end_frame();
    gl_finish();
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LevelSetsAfterEpsChange)->Unit(benchmark::kMillisecond)->UseRealTime();

// --view all drawn and read back (no PNG).
void BM_AllViewsDrawAndRead(benchmark::State& state) {
  Fixture& f = fixture();
  Renderer& rd = testing::renderer();
  const Rect full{0, 0, kW, kH};
  TaskViewOptions o;
  o.view = default_view(layout_all(full).task, f.snap);
  std::vector<std::uint8_t> rgba;
  for (auto _ : state) {
    f.fb.bind();
    rd.begin_frame(kW, kH);
    rd.draw_all(full, f.snap, o);
    rd.end_frame();
    f.fb.read_rgba(rgba);
    benchmark::DoNotOptimize(rgba.data());
  }
}
BENCHMARK(BM_AllViewsDrawAndRead)->Unit(benchmark::kMillisecond)->UseRealTime();

// One 1280x720 PNG as the headless mode writes it (libspng, no filter, level 1).
void BM_PngEncode(benchmark::State& state) {
  Fixture& f = fixture();
  Renderer& rd = testing::renderer();
  const Rect full{0, 0, kW, kH};
  TaskViewOptions o;
  o.view = default_view(layout_all(full).task, f.snap);
  f.fb.bind();
  rd.begin_frame(kW, kH);
  rd.draw_all(full, f.snap, o);
  rd.end_frame();
  std::vector<std::uint8_t> rgba;
  f.fb.read_rgba(rgba);
  const auto path = (std::filesystem::temp_directory_path() / "panservo_bench.png").string();
  for (auto _ : state) write_png_rgb(path, rgba.data(), kW, kH);
  std::filesystem::remove(path);
}
BENCHMARK(BM_PngEncode)->Unit(benchmark::kMillisecond)->UseRealTime();

// The headless pipeline: draw, read back, PNG on worker threads; frames per second sustained.
void BM_HeadlessAllWithPng(benchmark::State& state) {
  Fixture& f = fixture();
  Renderer& rd = testing::renderer();
  const Rect full{0, 0, kW, kH};
  TaskViewOptions o;
  o.view = default_view(layout_all(full).task, f.snap);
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
    f.fb.bind();
    rd.begin_frame(kW, kH);
    rd.draw_all(full, f.snap, o);
    rd.end_frame();
    f.fb.read_rgba(rgba);
    writer.submit(k++ % 32, std::move(rgba));
    rgba = {};
  }
  writer.finish();
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_HeadlessAllWithPng)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

}  // namespace
}  // namespace panservo::render

BENCHMARK_MAIN();
