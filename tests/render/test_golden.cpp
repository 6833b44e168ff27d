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
  const Rect task_rect = what == What::all ? layout_all(full).task : full;
  task.view = default_view(task_rect, snapshot_of(scene));
  switch (what) {
    case What::task:
      rd.draw_task(full, s, task);
      break;
    case What::image:
      rd.draw_image(full, s);
      break;
    case What::plots:
      rd.draw_plots(full, s);
      break;
    case What::all:
      rd.draw_all(full, s, task);
      break;
  }
  rd.end_frame();
  const cv::Mat actual = fb.read_bgr();

  const fs::path baseline =
      fs::path(PANSERVO_SOURCE_DIR) / "assets" / "baselines" / (name + ".png");
  const char* update = std::getenv("PANSERVO_UPDATE_BASELINES");
  if (update && std::string(update) == "1") {
    fs::create_directories(baseline.parent_path());
    ASSERT_TRUE(cv::imwrite(baseline.string(), actual)) << "cannot write " << baseline;
    std::printf("rewrote baseline %s\n", baseline.c_str());
    return;
  }
  const cv::Mat expected = cv::imread(baseline.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(expected.empty()) << "no baseline " << baseline
                                 << "; make it with PANSERVO_UPDATE_BASELINES=1 (docs/testing.md)";
  const fs::path out_dir = fs::path(PANSERVO_BINARY_DIR) / "tests" / "render" / "output";
  if (expected.size() != actual.size()) {
    fs::create_directories(out_dir);
    const fs::path a = out_dir / (name + "_actual.png");
    cv::imwrite(a.string(), actual);
    FAIL() << name << ": size " << actual.cols << "x" << actual.rows << " but the baseline is "
           << expected.cols << "x" << expected.rows << "; actual written to " << a;
  }
  cv::Mat diff;
  cv::absdiff(actual, expected, diff);
  std::vector<cv::Mat> ch;
  cv::split(diff, ch);
  cv::Mat maxc = cv::max(cv::max(ch[0], ch[1]), ch[2]);
  const cv::Mat bad = maxc > kPixelThreshold;
  const double fraction = cv::countNonZero(bad) / static_cast<double>(bad.total());
  if (fraction > kMaxFraction) {
    fs::create_directories(out_dir);
    const fs::path a = out_dir / (name + "_actual.png"), d = out_dir / (name + "_diff.png");
    cv::Mat vis;
    cv::cvtColor(expected, vis, cv::COLOR_BGR2GRAY);
    cv::cvtColor(vis / 3 + 170, vis, cv::COLOR_GRAY2BGR);
    vis.setTo(cv::Scalar(0, 0, 255), bad);
    cv::imwrite(a.string(), actual);
    cv::imwrite(d.string(), vis);
    FAIL() << name << ": " << fraction * 100 << "% of pixels differ by more than "
           << kPixelThreshold << " levels (allowed " << kMaxFraction * 100 << "%); actual image "
           << a << ", diff (differing pixels red) " << d;
  }
}

TEST(Golden, TaskViewDefaultScene) {
  golden("task_default_t3", testing::default_scene(), 3.0, What::task, 640, 480);
}

TEST(Golden, TaskViewKrOnCameraSlice) {
  golden("task_kr_camera_t1", testing::default_scene({"nf.kind=\"kr\""}), 1.0, What::task, 640, 480,
         Slice::camera);
}

TEST(Golden, ImageView) {
  golden("image_default_t2", testing::default_scene(), 2.0, What::image, 560, 240);
}

TEST(Golden, Plots) {
  golden("plots_default_t8", testing::default_scene(), 8.0, What::plots, 560, 520);
}

TEST(Golden, AllViews) {
  golden("all_default_t5", testing::default_scene(), 5.0, What::all, 1280, 720);
}

}  // namespace
}  // namespace panservo::render
