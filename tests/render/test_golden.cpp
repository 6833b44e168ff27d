// Golden images of the views on fixed scenes and times (assets/baselines/*.png), compared with
// a per-pixel threshold and a maximum fraction of differing pixels (llvmpipe's output differs
// by a few levels between CPUs and Mesa versions). On failure the actual image and a diff are
// written to <build>/tests/render/output/ and the message says where.
// PANSERVO_UPDATE_BASELINES=1 rewrites the baselines instead (docs/testing.md).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/golden.hpp"
#include "render_test_util.hpp"

namespace panservo::render {
namespace {

namespace fs = std::filesystem;

// A pixel differs when a channel differs by more than this; the image fails when more than
// kMaxFraction of its pixels differ.
constexpr int kPixelThreshold = 40;
constexpr double kMaxFraction = 0.005;

enum class What { task, image, plots, all };

void golden(const std::string& name, const Scene& scene, double t, What what, int w, int h,
            Slice slice = Slice::goal) {
  const Snapshot s = testing::run_to(scene, t);
  Renderer& rd = testing::renderer();
  Framebuffer fb(w, h);
  rd.begin_frame(w, h);
  const Rect full{0, 0, static_cast<double>(w), static_cast<double>(h)};
  TaskViewOptions task;
  task.slice = slice;
  const Rect task_rect = what == What::all ? tile_for<TaskViewOptions>(full, Snapshot{}) : full;
  task.view = default_view(task_rect, snapshot_of(scene));
  switch (what) {
    case What::task:
      draw(rd, full, s, task);
      break;
    case What::image:
      draw(rd, full, s, ImageViewOptions{});
      break;
    case What::plots:
      draw(rd, full, s, PlotOptions{});
      break;
    case What::all:
      draw_all(rd, full, s, ViewOptions(task));
      break;
  }
  rd.end_frame();
  panservo::test::expect_matches_baseline(
      name, fb.read_bgr(), fs::path(PANSERVO_BINARY_DIR) / "tests" / "render" / "output",
      {kPixelThreshold, kMaxFraction});
}

TEST(Golden, TaskViewDefaultScene) {
  golden("task_default_t3", testing::reference_scene(), 3.0, What::task, 640, 480);
}

TEST(Golden, TaskViewKrOnCameraSlice) {
  golden("task_kr_camera_t1", testing::reference_scene({"nf.kind=\"kr\""}), 1.0, What::task, 640,
         480, Slice::camera);
}

TEST(Golden, ImageView) {
  golden("image_default_t2", testing::reference_scene(), 2.0, What::image, 560, 240);
}

TEST(Golden, Plots) {
  golden("plots_default_t8", testing::reference_scene(), 8.0, What::plots, 560, 520);
}

TEST(Golden, AllViews) {
  golden("all_default_t5", testing::reference_scene(), 5.0, What::all, 1280, 720);
}

}  // namespace
}  // namespace panservo::render
