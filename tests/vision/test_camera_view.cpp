// The camera views (docs/rendering.md, "The camera view"): the Camera capability's frame drawn
// by the render view "camera" into a headless framebuffer, checked pixel by pixel against the
// frame itself: the image where the texture puts it, each marker's outline where detection
// found it, LOST on an occluded frame; and the task view's marking of the drop-outs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "common/process.hpp"

#include "panservo/core/capabilities.hpp"
#include "panservo/render/style.hpp"
#include "panservo/render/views.hpp"
#include "panservo/scene/trace.hpp"
#include "render/render_test_util.hpp"

namespace panservo::render {
namespace {

constexpr int kW = 800, kH = 600;
const Rect kRect{30, 20, 720, 560};  // offset, so that drawing outside it shows

Scene vision_scene(const char* name) {
  return load_scene_file(std::string(PANSERVO_SOURCE_DIR "/assets/scenes/") + name);
}

template <class F>
cv::Mat frame(F draw) {
  return testing::draw_frame(kW, kH, draw);
}

cv::Mat draw_camera(const Snapshot& s) {
  return frame([&](Renderer& rd) { view_named("camera").draw(rd, kRect, s, ViewOptions{}); });
}

cv::Vec3b bgr(const Color& c) {
  auto q = [](float f) { return static_cast<unsigned char>(std::lround(f * 255)); };
  return {q(c.b), q(c.g), q(c.r)};
}

bool near(const cv::Vec3b& a, const cv::Vec3b& b, int tol) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(a[k] - b[k]) > tol) return false;
  return true;
}

// Whether a pixel within `radius` of (x, y) has colour c.
bool colour_near(const cv::Mat& img, double x, double y, const cv::Vec3b& c, int radius = 2) {
  const int cx = static_cast<int>(std::floor(x)), cy = static_cast<int>(std::floor(y));
  for (int j = cy - radius; j <= cy + radius; ++j)
    for (int i = cx - radius; i <= cx + radius; ++i)
      if (i >= 0 && j >= 0 && i < img.cols && j < img.rows && near(img.at<cv::Vec3b>(j, i), c, 40))
        return true;
  return false;
}

long count_colour(const cv::Mat& img, const Rect& r, const cv::Vec3b& c, int tol) {
  long n = 0;
  for (int j = static_cast<int>(r.y); j < static_cast<int>(r.y + r.h); ++j)
    for (int i = static_cast<int>(r.x); i < static_cast<int>(r.x + r.w); ++i)
      if (near(img.at<cv::Vec3b>(j, i), c, tol)) ++n;
  return n;
}

TEST(CameraView, TheCapabilityGivesTheFrameTheSnapshotHolds) {
  const Snapshot s = testing::run_to(vision_scene("vision.toml"), 2.0);
  ASSERT_TRUE(s.camera);
  const CameraFrame& f = *s.camera;
  EXPECT_EQ(f.width, 640);
  EXPECT_EQ(f.height, 480);
  EXPECT_EQ(f.pixels.size(), 640u * 480u);
  EXPECT_TRUE(f.valid);
  EXPECT_EQ(f.found, 3);
  EXPECT_NEAR(f.t, 2.0, 1.0 / 30 + 1e-9);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(f.markers[i].found) << i;
    EXPECT_EQ(f.markers[i].id, i);  // vision.toml's ids are 0, 1, 2
  }
  // In order along the image (in I), each y within 0.01 of the sensor map's at the state now.
  EXPECT_LT(f.markers[0].y, f.markers[1].y);
  EXPECT_LT(f.markers[1].y, f.markers[2].y);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f.markers[i].y, s.current.y[i], 0.02) << i;
  // No camera, no frame: the default scene's snapshot has none.
  EXPECT_FALSE(
      snapshot_of(load_scene_file(PANSERVO_SOURCE_DIR "/assets/scenes/default.toml")).camera);
}

TEST(CameraView, DrawsTheImageAndEachMarkerOutlineWhereItWasDetected) {
  const Snapshot s = testing::run_to(vision_scene("vision.toml"), 2.0);
  ASSERT_TRUE(s.camera);
  const CameraFrame& f = *s.camera;
  ASSERT_TRUE(f.valid);
  const cv::Mat img = draw_camera(s);
  const Rect ir = camera_image_rect(kRect, f.width, f.height);
  ASSERT_GT(ir.w, 320);
  ASSERT_LE(ir.x + ir.w, kRect.x + kRect.w);
  ASSERT_LE(ir.y + ir.h, kRect.y + kRect.h);
  const double sx = ir.w / f.width, sy = ir.h / f.height;
  auto to_px = [&](double u, double v) {
    return std::array<double, 2>{ir.x + (u + 0.5) * sx, ir.y + (v + 0.5) * sy};
  };
  // The texture: grey pixels equal to the frame's, where the image is flat (no overlay there:
  // the bottom rows, below the beacon).
  int checked = 0;
  for (int v = f.height - 40; v < f.height - 4; v += 9)
    for (int u = 4; u < f.width - 4; u += 37) {
      const std::uint8_t g = f.pixels[static_cast<std::size_t>(v) * f.width + u];
      bool flat = true;
      for (int dv = -2; dv <= 2; ++dv)
        for (int du = -2; du <= 2; ++du)
          flat = flat &&
                 std::abs(f.pixels[static_cast<std::size_t>(v + dv) * f.width + u + du] - g) <= 2;
      if (!flat) continue;
      const auto p = to_px(u, v);
      const cv::Vec3b got =
          img.at<cv::Vec3b>(static_cast<int>(std::floor(p[1])), static_cast<int>(std::floor(p[0])));
      EXPECT_TRUE(near(got, cv::Vec3b(g, g, g), 4))
          << "image pixel (" << u << ", " << v << ") = " << int(g) << ", drawn " << got;
      ++checked;
    }
  EXPECT_GT(checked, 20);
  // Each found marker's outline: its colour at the middle of every edge, within 2 px.
  for (int i = 0; i < 3; ++i) {
    const CameraMarker& m = f.markers[i];
    ASSERT_TRUE(m.found);
    const cv::Vec3b c = bgr(style::kFeature[i]);
    for (int e = 0; e < 4; ++e) {
      const auto& a = m.corners[e];
      const auto& b = m.corners[(e + 1) % 4];
      const auto p = to_px((a[0] + b[0]) / 2, (a[1] + b[1]) / 2);
      EXPECT_TRUE(colour_near(img, p[0], p[1], c)) << "marker " << i << " edge " << e;
    }
    // And not at the middle of the image's left edge, far from every marker.
    const auto q = to_px(4, f.height / 2.0);
    EXPECT_FALSE(colour_near(img, q[0], q[1], c, 1)) << i;
  }
  // A valid frame carries no LOST flag.
  EXPECT_EQ(count_colour(img, {ir.x + 8, ir.y + 8, 40, 20}, bgr(style::kWarn), 30), 0);
  // Nothing is drawn outside the view's rectangle.
  const cv::Mat blank = frame([](Renderer&) {});
  long outside = 0;
  for (int j = 0; j < kH; ++j)
    for (int i = 0; i < kW; ++i)
      if (!kRect.contains({i + 0.5, j + 0.5}) &&
          img.at<cv::Vec3b>(j, i) != blank.at<cv::Vec3b>(j, i))
        ++outside;
  EXPECT_EQ(outside, 0);
}

TEST(CameraView, AnOccludedFrameIsFlaggedLost) {
  // vision-occluded.toml: a band half the image wide crosses it during [7, 8) s.
  const Snapshot s = testing::run_to(vision_scene("vision-occluded.toml"), 7.5);
  ASSERT_TRUE(s.camera);
  const CameraFrame& f = *s.camera;
  EXPECT_FALSE(f.valid);
  EXPECT_LT(f.found, 3);
  const cv::Mat img = draw_camera(s);
  const Rect ir = camera_image_rect(kRect, f.width, f.height);
  // The flag's red box at the image's top left, and the red frame round the image.
  EXPECT_GT(count_colour(img, {ir.x + 8, ir.y + 8, 40, 20}, bgr(style::kWarn), 30), 400);
  EXPECT_TRUE(colour_near(img, ir.x + ir.w / 2, ir.y + 3, bgr(style::kWarn), 2));
  EXPECT_TRUE(colour_near(img, ir.x + ir.w / 2, ir.y + ir.h - 4, bgr(style::kWarn), 2));
}

TEST(CameraView, TheTaskViewMarksWhereDetectionFailed) {
  const Color kLost{0.85f, 0.10f, 0.75f, 1};  // task_view.cpp's
  auto lost_pixels = [&](const char* scene, double t) {
    const Scene sc = vision_scene(scene);
    const Snapshot s = testing::run_to(sc, t);
    long invalid = 0;
    for (const Sample& q : s.trace) invalid += q.valid ? 0 : 1;
    TaskViewOptions o;
    o.view = default_view(kRect, s);
    const cv::Mat img = frame([&](Renderer& rd) { draw(rd, kRect, s, o); });
    return std::pair<long, long>{invalid, count_colour(img, kRect, bgr(kLost), 20)};
  };
  const auto [invalid_ok, drawn_ok] = lost_pixels("vision.toml", 6.0);
  EXPECT_EQ(invalid_ok, 0);
  EXPECT_EQ(drawn_ok, 0);
  const auto [invalid_occ, drawn_occ] = lost_pixels("vision-occluded.toml", 9.0);
  EXPECT_GT(invalid_occ, 10);
  EXPECT_GT(drawn_occ, 30);  // the trajectory's lost stretches, and the legend's swatch
}

TEST(CameraView, TheAllLayoutHasACameraOnlyWithOne) {
  const Rect full{0, 0, 1280, 720};
  Snapshot with;
  with.camera = std::make_shared<CameraFrame>();
  const std::vector<Tile> plain = layout_all(full, Snapshot{}), cam = layout_all(full, with);
  const auto tile = [](const std::vector<Tile>& l, const char* name) {
    return tile_of(l, view_named(name));
  };
  EXPECT_EQ(tile(plain, "camera").w, 0);
  // The right column widens so that the image line beside the camera keeps its labels apart.
  EXPECT_LT(tile(cam, "task").w, tile(plain, "task").w);
  EXPECT_GE(tile(cam, "image").w, 340);
  EXPECT_GT(tile(cam, "camera").w, 280);
  EXPECT_DOUBLE_EQ(tile(cam, "image").x + tile(cam, "image").w,
                   tile(cam, "camera").x);  // beside the image view
  EXPECT_DOUBLE_EQ(tile(cam, "camera").x + tile(cam, "camera").w, full.w);
}

// The GUI's camera panel (app/gui/panels/camera_panel.cpp), in the GUI as a user runs it.
namespace fs = std::filesystem;

const std::string kBin = std::string(PANSERVO_BINARY_DIR) + "/panservo";

panservo::test::CmdRun gui(const std::string& dir, const std::string& args) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  return panservo::test::run_command("cd " + dir + " && PANSERVO_CONFIG_DIR=" + dir + "/cfg " +
                                     args);
}

std::string scene_path(const char* name) {
  return std::string(PANSERVO_SOURCE_DIR "/assets/scenes/") + name;
}

// Pixels of the panel's LOST red (IM_COL32(220, 30, 20)), within 3 a channel.
long lost_red(const cv::Mat& img) {
  return count_colour(img, {0, 0, static_cast<double>(img.cols), static_cast<double>(img.rows)},
                      cv::Vec3b(20, 30, 220), 3);
}

TEST(CameraPanel, TheHeadlessGuiFlagsAnOccludedFrameLost) {
  // --deterministic: 150 frames of 1/60 s end at t = 2.5 s, when vision-occluded.toml's first
  // band hides the left marker; vision.toml's camera sees all three then.
  long red[2] = {0, 0};
  const char* scenes[2] = {"vision-occluded.toml", "vision.toml"};
  for (int k = 0; k < 2; ++k) {
    const std::string dir = ::testing::TempDir() + "camera_panel_" + std::to_string(k);
    const panservo::test::CmdRun r =
        gui(dir, kBin + " gui --headless --deterministic --frames 150 --size 1280x800 --scene " +
                     scene_path(scenes[k]) + " --screenshot shot.png");
    ASSERT_EQ(r.status, 0) << r.out;
    const cv::Mat img = cv::imread(dir + "/shot.png", cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << r.out;
    red[k] = lost_red(img);
  }
  std::printf("LOST red pixels: %ld occluded, %ld clear\n", red[0], red[1]);
  EXPECT_GT(red[0], 300);  // the LOST box and the red frame round the image
  EXPECT_EQ(red[1], 0);
}

// The GUI's prediction of a scene with a camera runs the plant with its own sensor: it would
// otherwise stop at t = 0 with the landmark "lost", before the camera's first frame.
TEST(CameraPanel, ThePredictionOfAVisionSceneRunsItsHorizon) {
  const std::string dir = ::testing::TempDir() + "camera_ghost";
  const panservo::test::CmdRun r =
      gui(dir, kBin + " gui --headless --frames 4 --size 800x600 --scene " +
                   scene_path("vision.toml") + " --dump-ghost ghost.csv");
  ASSERT_EQ(r.status, 0) << r.out;
  const TraceFile g = read_trace_csv(dir + "/ghost.csv");
  ASSERT_GT(g.rows.size(), 100u) << r.out;
  const int t = g.column("t"), valid = g.column("valid");
  EXPECT_GT(g.rows.back()[static_cast<std::size_t>(t)], 2.0);
  for (const auto& row : g.rows) EXPECT_EQ(row[static_cast<std::size_t>(valid)], 1.0);
}

// Grey pixels of the synthetic camera's background (r = g = b in [95, 130]).
long camera_grey(const cv::Mat& img) {
  long n = 0;
  for (int j = 0; j < img.rows; ++j)
    for (int i = 0; i < img.cols; ++i) {
      const cv::Vec3b c = img.at<cv::Vec3b>(j, i);
      if (c[0] >= 95 && c[0] <= 130 && std::abs(c[0] - c[1]) <= 1 && std::abs(c[1] - c[2]) <= 1)
        ++n;
    }
  return n;
}

TEST(CameraPanel, ARealWindowUnderXvfbShowsTheCameraImage) {
  ASSERT_EQ(std::system("command -v xvfb-run >/dev/null"), 0)
      << "xvfb-run is missing (Debian package xvfb)";
  long grey[2] = {0, 0};
  const std::string scenes[2] = {scene_path("vision.toml"),
                                 PANSERVO_SOURCE_DIR "/tests/scenes/model_example.toml"};
  for (int k = 0; k < 2; ++k) {
    const std::string dir = ::testing::TempDir() + "camera_window_" + std::to_string(k);
    const panservo::test::CmdRun r = gui(
        dir, "echo '40 press f12' > script.txt && xvfb-run -a -s '-screen 0 1280x800x24' " + kBin +
                 " gui --frames 50 --size 1280x800 --script script.txt --scene " + scenes[k]);
    ASSERT_EQ(r.status, 0) << r.out;
    cv::Mat img;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".png") img = cv::imread(e.path().string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << "no F12 screenshot\n" << r.out;
    grey[k] = camera_grey(img);
  }
  std::printf("camera grey pixels: %ld with a camera, %ld without\n", grey[0], grey[1]);
  // The image beside the image line is some 190 x 140 pixels, most of it the camera's grey
  // background.
  EXPECT_GT(grey[0], 15000) << "without a camera: " << grey[1];
  EXPECT_LT(grey[1], 10000);
}

}  // namespace
}  // namespace panservo::render
