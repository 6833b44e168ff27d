// Golden-image comparison shared by the image tests (render::compare_images): a per-pixel
// threshold and a maximum fraction of differing pixels (llvmpipe's output differs by a few
// levels between CPUs and Mesa versions). On failure the actual image and a diff are written to
// `out_dir` and the message says where; PANSERVO_UPDATE_BASELINES=1 rewrites the baseline instead.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "panservo/render/image_compare.hpp"

namespace panservo::test {

struct GoldenTolerance {
  int pixel_threshold = 40;     // a pixel differs when a channel differs by more than this
  double max_fraction = 0.005;  // the image fails when more of its pixels differ
};

inline void expect_matches_baseline(const std::string& name, const cv::Mat& actual,
                                    const std::filesystem::path& out_dir,
                                    GoldenTolerance tol = {}) {
  namespace fs = std::filesystem;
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
  fs::create_directories(out_dir);
  const fs::path a = out_dir / (name + "_actual.png"), d = out_dir / (name + "_diff.png");
  if (expected.size() != actual.size()) {
    cv::imwrite(a.string(), actual);
    FAIL() << name << ": size " << actual.cols << "x" << actual.rows << " but the baseline is "
           << expected.cols << "x" << expected.rows << "; actual written to " << a;
  }
  render::ImageTolerance t;
  t.threshold = tol.pixel_threshold;
  t.max_share = tol.max_fraction;
  const render::ImageComparison c = render::compare_images(expected, actual, t);
  if (!c.passed) {
    cv::imwrite(a.string(), actual);
    cv::imwrite(d.string(), render::diff_image(expected, c, t.threshold));
    ADD_FAILURE() << name << ": " << c.share * 100 << "% of pixels differ by more than "
                  << tol.pixel_threshold << " levels (allowed " << tol.max_fraction * 100
                  << "%); actual image " << a << ", diff (differing pixels red) " << d;
  }
}

}  // namespace panservo::test
