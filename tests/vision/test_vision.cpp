// The camera in front of the back-ends (docs/vision.md): real OpenCV rendering and detection,
// real Box2D, the panservo binary for the command line and bad input.
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#if PANSERVO_WITH_ARUCO
#include <opencv2/aruco.hpp>
#endif
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/process.hpp"
#include "common/small_fs.hpp"
#include "panservo/app/session.hpp"
#include "panservo/scene/scene.hpp"
#include "panservo/vision/vision.hpp"

namespace panservo {
namespace {

using test::panservo;
using vision::VisionBackend;

const std::string kScenes = std::string(PANSERVO_SOURCE_DIR) + "/assets/scenes/";
constexpr double kTolerance = 0.005;  // on y, the bound
constexpr const char* kNoAruco = "built without OpenCV's aruco (Debian: libopencv-contrib-dev)";

Scene vision_scene(std::vector<std::string> ov = {}) {
  return load_scene_file(kScenes + "vision.toml", ov);
}

// Every tile's corners in the image with a margin, facing the camera.
bool all_in_view(const std::array<vision::TileView, 3>& t, const vision::Intrinsics& k,
                 double margin) {
  for (const vision::TileView& v : t) {
    if (!v.front) return false;
    for (const auto& c : v.corner)
      if (c[0] < margin || c[0] > k.width - 1 - margin || c[1] < margin ||
          c[1] > k.height - 1 - margin)
        return false;
  }
  return true;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[static_cast<std::size_t>(q * (v.size() - 1))];
}

// A pose of the camera in V: p in a box in front of the beacon, alpha so that the three
// features are in the field of view.
Vec3 random_pose_in_v(const SensorModel& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> p1(-2.5, 2.5), p2(-6.0, -1.2), a(-1.2, 1.2);
  for (;;) {
    const Vec3 z(p1(rng), p2(rng), a(rng));
    if (in_visible_set(m, z)) return z;
  }
}

// The detector's y against c(z) over 200 random poses in V, at 640x480, through the back-end
// (render, detect, undistort, map to y) exactly as a run does.
// `complete`: every pose with all its tiles in view must be detected, within kTolerance.
void accuracy_over_random_poses(const std::vector<std::string>& ov, const char* what,
                                bool complete = true, double tolerance = kTolerance) {
  const Scene s = vision_scene(ov);
  const vision::VisionConfig& cfg = vision::vision_config(s);
  BackendInstance b = make_backend(s, "ideal");
  auto* cam = dynamic_cast<VisionBackend*>(b.backend.get());
  ASSERT_NE(cam, nullptr);
  std::mt19937_64 rng(11);
  std::vector<double> err, ms;
  double bias = 0;  // mean of y_i - c(z)_i, in pixels
  int in_view = 0, detected = 0;
  for (int i = 0; i < 200; ++i) {
    const Vec3 z = random_pose_in_v(s.sensor, rng);
    BodyState x;
    x.p1 = z[0];
    x.p2 = z[1];
    x.alpha = z[2];
    x.theta = z[2] + kPi / 2;
    cam->reset(x);
    const Measurement m = cam->measure();
    const bool view = all_in_view(vision::tile_views(s.sensor, cfg.intrinsics, cfg.marker_size, z),
                                  cfg.intrinsics, 3.0);
    in_view += view;
    if (view && complete) {
      EXPECT_TRUE(m.valid) << what << ": all in view but not detected at z = " << z.transpose();
    }
    if (!m.valid) continue;
    ++detected;
    const double e = (m.y - c(s.sensor, z)).cwiseAbs().maxCoeff();
    EXPECT_LT(e, tolerance) << what << ": z = " << z.transpose() << " y = " << m.y.transpose();
    err.push_back(e);
    bias += (m.y - c(s.sensor, z)).sum() / 3 * cfg.intrinsics.fx * s.sensor.tan_half_fov;
    ms.push_back(cam->last_frame().ms);
  }
  EXPECT_GE(in_view, 150) << "the sample should mostly be poses with every marker in view";
  std::printf(
      "[%s] 200 poses in V: %d with every tile in view, %d detected; |y - c(z)| max "
      "over i: median %.2e, 95%% %.2e, max %.2e; mean y - c(z) %+.3f px; detection "
      "median %.2f ms\n",
      what, in_view, detected, quantile(err, 0.5), quantile(err, 0.95), quantile(err, 1.0),
      bias / std::max<std::size_t>(1, err.size()), quantile(ms, 0.5));
}

// The kept detector (docs/vision.md, "Detectors"): the AprilTag library.
TEST(VisionAccuracy, TwoHundredRandomPosesInV) {
  accuracy_over_random_poses({}, "apriltag");
}

// A barrel lens with a little decentring.
const std::vector<std::string> kDistorted = {"vision.k1=-0.25", "vision.k2=0.08",
                                             "vision.p1=0.001"};

TEST(VisionAccuracy, TwoHundredRandomPosesInVWithLensDistortion) {
  accuracy_over_random_poses(kDistorted, "apriltag, distorted");
}

// In front of the procedural room: its edges and corners are no markers, and take none away.
TEST(VisionAccuracy, TwoHundredRandomPosesInVTextured) {
  accuracy_over_random_poses({"vision.background=texture", "vision.noise=2"}, "apriltag, textured");
}

// OpenCV's aruco on the same poses, for the comparison: it misses far markers and is less
// precise, so it is held only to what it gives (docs/vision.md).
TEST(VisionAccuracy, TwoHundredRandomPosesInVAruco) {
#if PANSERVO_WITH_ARUCO
  accuracy_over_random_poses({"vision.detector=aruco"}, "aruco", false, 0.01);
#else
  GTEST_SKIP() << kNoAruco;
#endif
}

// The tags are drawn from the AprilTag library's codes. They are OpenCV aruco's
// DICT_APRILTAG_* markers pixel for pixel, every id of every family, so that the beacon (and
// every golden image of it) is the one aruco drew before.
TEST(VisionTags, AprilTagImagesEqualAruco) {
#if PANSERVO_WITH_ARUCO
  const vision::EngineApi& api = vision::load_engine();
  ASSERT_NE(api.tag_cells, nullptr);
  const struct {
    vision::Family family;
    int dict;
    int codes;
  } families[] = {{vision::Family::tag36h11, cv::aruco::DICT_APRILTAG_36h11, 587},
                  {vision::Family::tag25h9, cv::aruco::DICT_APRILTAG_25h9, 35},
                  {vision::Family::tag16h5, cv::aruco::DICT_APRILTAG_16h5, 30},
                  {vision::Family::tag36h10, cv::aruco::DICT_APRILTAG_36h10, 2320}};
  for (const auto& f : families) {
    const cv::Ptr<cv::aruco::Dictionary> d = cv::aruco::getPredefinedDictionary(f.dict);
    ASSERT_EQ(d->bytesList.rows, f.codes);
    const int n = vision::tag_cells(f.family);
    int differ = 0;
    for (int id = 0; id < f.codes; ++id) {
      std::vector<std::uint8_t> cells = api.tag_cells(f.family, id);
      ASSERT_EQ(cells.size(), static_cast<std::size_t>(n * n));
      cv::Mat aruco;
      d->drawMarker(id, n, aruco, 1);
      const cv::Mat ours(n, n, CV_8U, cells.data());
      const int px = cv::countNonZero(ours != aruco);
      differ += px != 0;
      if (id <= 2) {
        EXPECT_EQ(px, 0) << "family " << n << " cells, id " << id;
      }
    }
    EXPECT_EQ(differ, 0) << "ids that differ, family of " << f.codes << " codes";
  }
  EXPECT_THROW(api.tag_cells(vision::Family::tag36h11, 587), std::runtime_error);
#else
  GTEST_SKIP() << kNoAruco;
#endif
}

// Without aruco the detector is refused naming the key and the package; with it, it runs.
TEST(VisionCli, ArucoDetectorNeedsItsPackage) {
  const test::CmdRun r = panservo("sim --scene " + kScenes +
                                  "vision.toml --set sim.duration=0.1 --set vision.detector=aruco");
#if PANSERVO_WITH_ARUCO
  EXPECT_EQ(r.status, 0) << r.out;
#else
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("vision.detector"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("libopencv-contrib-dev"), std::string::npos) << r.out;
#endif
}

// A marker outside the field of view: valid = 0, never a wrong y.
TEST(VisionAccuracy, AMarkerOutsideTheFieldOfViewGivesInvalid) {
  const Scene s = vision_scene();
  BackendInstance b = make_backend(s, "ideal");
  auto* cam = dynamic_cast<VisionBackend*>(b.backend.get());
  ASSERT_NE(cam, nullptr);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> p1(-2.5, 2.5), p2(-6.0, -1.2), a(-1.5, 1.5);
  int tried = 0, partial = 0;
  while (tried < 100) {
    const Vec3 z(p1(rng), p2(rng), a(rng));
    const Vec3 y = c(s.sensor, z);
    // Depths positive, exactly one or two features beyond the image's edge.
    const auto f = feature_frame(s.sensor, z[0], z[1], z[2]);
    if (!(f.D[0] > 0 && f.D[1] > 0 && f.D[2] > 0)) continue;
    const int out = (std::abs(y[0]) > 1) + (std::abs(y[1]) > 1) + (std::abs(y[2]) > 1);
    if (out == 0 || out == 3) continue;
    ++tried;
    BodyState x;
    x.p1 = z[0];
    x.p2 = z[1];
    x.alpha = z[2];
    cam->reset(x);
    const Measurement m = cam->measure();
    EXPECT_FALSE(m.valid) << "z = " << z.transpose() << " y = " << y.transpose();
    EXPECT_TRUE(m.y.allFinite());
    partial += cam->last_frame().markers > 0;
  }
  EXPECT_GT(partial, 20) << "the markers in view should be detected (and refused as a whole)";
}

// Watches every trace row: the safe command while the landmark is lost, and the detected y
// against c(z) at capture (the back-end's vision_y_err column) while it is not.
struct BrakeWatch final : SampleSink {
  int err_column = -1;
  int invalid = 0, invalid_not_braked = 0, valid = 0;
  double worst_y_err = 0;
  explicit BrakeWatch(const RobotBackend& b) {
    for (int i = 0; i < b.extra_count(); ++i)
      if (std::string(b.extra_name(i)) == "vision_y_err") err_column = i;
  }
  void on_sample(const Sample& s) override {
    if (s.valid) {
      ++valid;
      worst_y_err = std::max(worst_y_err, s.extra[err_column]);
      return;
    }
    ++invalid;
    if (!s.out.cmd.brake) ++invalid_not_braked;
  }
};

// A scene run to its end with a BrakeWatch on its samples.
struct WatchedRun {
  Session run;
  BrakeWatch watch;
  explicit WatchedRun(const Scene& scene) : run(scene), watch(run.backend()) {
    EXPECT_GE(watch.err_column, 0) << "no vision_y_err column";
    if (watch.err_column < 0) return;
    run.runner().add_sink(&watch);
    run.run_to_end();
  }
  // Within 5 cm and 0.03 rad of the goal at the end.
  void expect_at_goal(const char* why = "") {
    const GoalError e = goal_error(run.scene(), run.backend().state());
    EXPECT_LT(e.position, 0.05) << why;
    EXPECT_LT(e.alpha, 0.03) << why;
  }
};

// Every frame valid and within the tolerance of c(z), no loss, and at the goal at the end.
void expect_clean_convergence(WatchedRun& w) {
  EXPECT_LT(w.watch.worst_y_err, kTolerance);
  const RunStats& st = w.run.runner().stats();
  EXPECT_EQ(st.landmark_lost, 0);
  EXPECT_EQ(st.invalid_ticks, 0);
  w.expect_at_goal();
  EXPECT_EQ(dynamic_cast<VisionBackend&>(w.run.backend()).frames_lost(), 0);
}

TEST(VisionLoop, ConvergesOnTheVisionScene) {
  WatchedRun w(vision_scene());
  expect_clean_convergence(w);
  EXPECT_EQ(dynamic_cast<VisionBackend&>(w.run.backend()).frames(), 601);  // 20 s at 30 Hz, t = 0
}

TEST(VisionLoop, RidesThroughOcclusionsAndMotionBlurAndRecovers) {
  WatchedRun w(load_scene_file(kScenes + "vision-occluded.toml"));
  Session& run = w.run;
  const BrakeWatch& watch = w.watch;
  // Blur, noise and half-hidden markers never give a wrong y: valid frames stay within the
  // tolerance of c(z).
  EXPECT_GT(watch.valid, 1000);
  EXPECT_LT(watch.worst_y_err, kTolerance);
  std::printf("occluded run: %d valid rows, largest |y - c(z)| %.2e; %d invalid rows, all braked\n",
              watch.valid, watch.worst_y_err, watch.invalid);
  const RunStats& st = run.runner().stats();
  EXPECT_GE(st.landmark_lost, 2) << "the occluders should take the landmark away";
  EXPECT_GT(watch.invalid, 0);
  EXPECT_EQ(watch.invalid_not_braked, 0) << "a drop-out must give the safe command";
  w.expect_at_goal("not recovered after the drop-outs");
  EXPECT_TRUE(run.runner().last().valid);
}

TEST(VisionLoop, ConvergesOnTheTexturedScene) {
  WatchedRun w(load_scene_file(kScenes + "vision-textured.toml"));
  expect_clean_convergence(w);
  std::printf("textured run: largest |y - c(z)| %.2e over %d valid rows\n", w.watch.worst_y_err,
              w.watch.valid);
}

// An engine of a vision scene, to render poses and detect in them as a run does.
struct EngineAt {
  Scene scene;
  const vision::VisionConfig& cfg;
  std::unique_ptr<vision::Engine> engine;
  vision::RenderSettings r;
  EngineAt(const std::string& file, const std::vector<std::string>& ov)
      : scene(load_scene_file(kScenes + file, ov)),
        cfg(vision::vision_config(scene)),
        engine(vision::load_engine().make(vision::engine_setup(cfg, scene.sim.seed))) {
    r.optics_sigma = cfg.optics_blur;
    r.noise = cfg.noise;
  }
  void render(const Vec3& z, std::uint64_t seed, double motion_px = 0) {
    r.tiles = vision::tile_views(scene.sensor, cfg.intrinsics, cfg.marker_size, z);
    r.pan_px = z[2] * cfg.intrinsics.fx;
    r.seed = seed;
    r.motion_px = motion_px;
    engine->render(r);
  }
};

// A sweep of the camera: turned from feature 3 at the image's right edge to feature 1 at its
// left edge and back, at three distances, moving sideways, with the motion blur of the sweep.
std::vector<std::pair<Vec3, double>> sweep(const SensorModel& m) {
  std::vector<std::pair<Vec3, double>> out;
  for (double p2 : {-2.2, -3.5, -5.5}) {
    const double p1 = 0.3 * p2 + 1.0;
    const auto turn = [&](int i, double edge) {
      return std::atan(edge * m.tan_half_fov) - std::atan2((i - 1) * m.h - p1, -p2);
    };
    const double a0 = turn(2, 0.985), a1 = turn(0, -0.985);
    constexpr int kSteps = 60;
    for (int k = 0; k <= 2 * kSteps; ++k) {
      const double s = k <= kSteps ? k / double(kSteps) : 2 - k / double(kSteps);
      const double da = (a1 - a0) / kSteps;  // per frame
      out.push_back({Vec3(p1 + 0.3 * s, p2, a0 + s * (a1 - a0)), 0.5 * 320 * da});
    }
  }
  return out;
}

// Tracking gives what the whole frame gives (docs/vision.md, "Tracking"): the same markers,
// corners within 0.1 px, in every frame of a sweep to the edges of the field of view, with motion
// blur, in the textured room, with and without lens distortion; and every pose whose tiles are
// all in view is detected.
void tracked_equals_whole(const std::vector<std::string>& ov, const char* what) {
  EngineAt e("vision-textured.toml", ov);
  const auto frames = sweep(e.scene.sensor);
  const auto image = [&](const std::uint8_t* p) {
    return cv::Mat(e.cfg.intrinsics.height, e.cfg.intrinsics.width, CV_8U,
                   const_cast<std::uint8_t*>(p));
  };
  int tracked = 0, in_view = 0, lost_in_view = 0, since_whole = 0, longest = 0, after_all = 0;
  int verified = 0, tracked_markers = 0;
  bool all_before = false;
  double worst = 0;
  long compared = 0;
  double pixel_diff = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    e.render(frames[i].first, i + 1, frames[i].second);
    const vision::Detection t = e.engine->detect();
    // A tracked frame is drawn only in its windows: they must be the whole frame's pixels.
    std::vector<cv::Mat> windows;
    const auto region = [](const vision::Detection& d, int k) {
      return cv::Rect(d.window[k][0], d.window[k][1], d.window[k][2], d.window[k][3]);
    };
    if (t.tracked)
      for (int k = 0; k < t.windows; ++k)
        windows.push_back(image(e.engine->drawn())(region(t, k)).clone());
    const vision::Detection w = e.engine->detect_whole();
    for (int k = 0; k < static_cast<int>(windows.size()); ++k) {
      pixel_diff = std::max(
          pixel_diff, cv::norm(windows[k], image(e.engine->frame())(region(t, k)), cv::NORM_INF));
      compared += windows[k].total();
    }
    tracked += t.tracked;
    if (t.tracked)
      for (int m = 0; m < 3; ++m) verified += t.verified[m], ++tracked_markers;
    after_all += all_before;
    all_before = t.found[0] && t.found[1] && t.found[2];
    since_whole = t.tracked ? since_whole + 1 : 0;
    longest = std::max(longest, since_whole);
    const bool view = all_in_view(e.r.tiles, e.cfg.intrinsics, 3.0);
    in_view += view;
    lost_in_view += view && !(t.found[0] && t.found[1] && t.found[2]);
    for (int m = 0; m < 3; ++m) {
      ASSERT_EQ(t.found[m], w.found[m]) << what << ": frame " << i << " marker " << m;
      if (!t.found[m]) continue;
      for (int k = 0; k < 4; ++k)
        for (int j = 0; j < 2; ++j) {
          worst = std::max(worst, std::abs(t.corners[m][k][j] - w.corners[m][k][j]));
          EXPECT_NEAR(t.corners[m][k][j], w.corners[m][k][j], 0.1)
              << what << ": frame " << i << " marker " << m << " corner " << k;
        }
    }
  }
  EXPECT_EQ(pixel_diff, 0) << what << ": the windows as drawn differ from the whole frame";
  EXPECT_GT(compared, 1000000) << what;
  EXPECT_EQ(lost_in_view, 0) << what;
  EXPECT_GT(in_view, static_cast<int>(frames.size()) / 2) << what;
  // Tracked whenever the frame before had all three, but for the whole frames due every N.
  EXPECT_GE(tracked, after_all * 9 / 10) << what;
  EXPECT_LE(longest, e.cfg.full_frame_every - 1) << what << ": a whole frame every N";
  // Most tracked markers are verified at their prediction, without the detector.
  EXPECT_GE(verified, tracked_markers * 8 / 10) << what;
  std::printf(
      "[%s] %zu frames, %d with every tile in view, %d tracked (%d of their %d markers verified "
      "at the prediction); largest corner difference to the whole frame %.2g px; %ld window "
      "pixels drawn, largest difference to the whole frame's %g\n",
      what, frames.size(), in_view, tracked, verified, tracked_markers, worst, compared,
      pixel_diff);
}

TEST(VisionTracking, TrackedEqualsWholeFrameToTheEdgesUnderBlur) {
  tracked_equals_whole({}, "textured");
}
TEST(VisionTracking, TrackedEqualsWholeFrameWithLensDistortion) {
  tracked_equals_whole(kDistorted, "textured, distorted");
}

// A tracked frame's windows are drawn as the whole frame draws them, whatever the optics' blur,
// motion blur, brightness, occluder and noise: pixel for pixel.
TEST(VisionTracking, WindowsAreDrawnAsTheWholeFrame) {
  for (const char* blur : {"0", "0.3", "1.2", "1.6"}) {
    EngineAt e("vision-textured.toml", {std::string("vision.blur=") + blur, "vision.noise=4"});
    const Vec3 z = e.scene.initial.z();
    e.render(z, 1);
    ASSERT_TRUE(e.engine->detect().found[2]) << blur;
    int tracked = 0;
    for (int i = 0; i < 6; ++i) {
      e.r.brightness = i % 2 ? 0.8 : 1.0;
      e.r.occluder_x0 = i == 3 ? 300 : 0;  // over the middle marker: lost, then whole
      e.r.occluder_x1 = i == 3 ? 330 : 0;
      e.render(Vec3(z[0] + 0.01 * i, z[1], z[2] + 0.004 * i), i + 2, i % 3 * 2.0);
      const vision::Detection d = e.engine->detect();
      if (!d.tracked) continue;
      ++tracked;
      const cv::Mat drawn(480, 640, CV_8U, const_cast<std::uint8_t*>(e.engine->drawn()));
      std::vector<std::pair<cv::Rect, cv::Mat>> windows;
      for (int k = 0; k < d.windows; ++k) {
        const cv::Rect r(d.window[k][0], d.window[k][1], d.window[k][2], d.window[k][3]);
        windows.emplace_back(r, drawn(r).clone());
      }
      const cv::Mat whole(480, 640, CV_8U, const_cast<std::uint8_t*>(e.engine->frame()));
      for (const auto& [r, px] : windows)
        EXPECT_EQ(cv::norm(px, whole(r), cv::NORM_INF), 0) << "blur " << blur << " frame " << i;
    }
    EXPECT_GE(tracked, 4) << blur;
  }
}

// The whole frame after a lost frame, when a marker is not in its window, and every N frames.
TEST(VisionTracking, FallsBackToTheWholeFrame) {
  EngineAt e("vision-textured.toml", {"vision.full_frame_every=5"});
  const Vec3 z = e.scene.initial.z();
  const auto step = [&](const Vec3& at, std::uint64_t seed) {
    e.render(at, seed);
    return e.engine->detect();
  };
  // Every 5th frame whole, the others in windows.
  for (int i = 0; i < 12; ++i) {
    const vision::Detection d = step(z, i + 1);
    EXPECT_TRUE(d.found[0] && d.found[1] && d.found[2]) << i;
    EXPECT_EQ(d.tracked, i % 5 != 0) << i;
    EXPECT_EQ(d.windows == 1, i % 5 == 0) << i;
    EXPECT_EQ(d.searched, 0) << i << ": whole, or every marker verified";
  }
  // A jump of the camera: the windows miss, the whole frame finds them.
  const Vec3 turned(z[0], z[1], z[2] + 0.2);
  vision::Detection d = step(turned, 20);
  EXPECT_FALSE(d.tracked);
  EXPECT_FALSE(d.verified[0] || d.verified[1] || d.verified[2]) << "the predictions miss";
  EXPECT_GE(d.searched, 1) << "the detector's windows were tried first";
  EXPECT_TRUE(d.found[0] && d.found[1] && d.found[2]);
  EXPECT_TRUE(step(turned, 21).tracked);
  // A lost frame (an occluder over the image), then the whole frame.
  e.r.occluder_x0 = 0;
  e.r.occluder_x1 = 640;
  d = step(turned, 22);
  EXPECT_FALSE(d.found[0] || d.found[1] || d.found[2]);
  e.r.occluder_x1 = 0;
  d = step(turned, 23);
  EXPECT_FALSE(d.tracked);
  EXPECT_EQ(d.windows, 1) << "after a lost frame, only the whole frame";
  EXPECT_TRUE(d.found[0] && d.found[1] && d.found[2]);
  EXPECT_TRUE(step(turned, 24).tracked);
  // restart_tracking (a reset of the back-end): the whole frame.
  e.engine->restart_tracking();
  EXPECT_EQ(step(turned, 25).windows, 1);
}

// The detection `d` of the engine's current frame is what the whole frame gives: the same
// markers, corners within 0.1 px.
void expect_as_whole(vision::Engine& e, const vision::Detection& d, const std::string& when) {
  const vision::Detection w = e.detect_whole();
  for (int m = 0; m < 3; ++m) {
    ASSERT_EQ(d.found[m], w.found[m]) << when << ": marker " << m;
    if (!d.found[m]) continue;
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 2; ++j)
        EXPECT_NEAR(d.corners[m][k][j], w.corners[m][k][j], 0.1)
            << when << ": marker " << m << " corner " << k;
  }
}

// A tracked frame first verifies each marker at its prediction (docs/vision.md, "Tracking"):
// refined to its edges' fixed point and read as its own code. Markers where they were predicted
// are verified, with the whole frame's corners, in each family and with either detector.
// Another marker where one was predicted (two tiles swapped) or a marker half hidden is not
// verified: the frame is then what the detector finds, as in the whole frame.
TEST(VisionTracking, OnlyTheMarkerItselfIsVerified) {
  std::vector<std::vector<std::string>> setups = {
      {}, {"vision.family=25h9"}, {"vision.family=16h5"}, {"vision.blur=1.6", "vision.noise=4"}};
#if PANSERVO_WITH_ARUCO
  setups.push_back({"vision.detector=aruco"});
#endif
  for (const auto& ov : setups) {
    const std::string what = ov.empty() ? "36h11" : ov[0];
    EngineAt e("vision-textured.toml", ov);
    const Vec3 z = e.scene.initial.z();
    const auto as_whole = [&](const vision::Detection& d, const std::string& when) {
      expect_as_whole(*e.engine, d, what + ", " + when);
    };
    const auto all = [](const std::array<bool, 3>& f) { return f[0] && f[1] && f[2]; };
    // Moving as predicted: every marker verified.
    for (int i = 0; i < 6; ++i) {
      e.render(Vec3(z[0] + 0.01 * i, z[1], z[2] + 0.003 * i), i + 1);
      const vision::Detection d = e.engine->detect();
      ASSERT_TRUE(all(d.found)) << what << ", frame " << i;
      EXPECT_EQ(d.tracked, i > 0) << what << ", frame " << i;
      EXPECT_EQ(all(d.verified), i > 0) << what << ", frame " << i;
      as_whole(d, "frame " + std::to_string(i));
    }
    // Markers 1 and 3 swapped: each is where the other was predicted. Neither is verified; the
    // detector finds each in the other's window.
    const Vec3 at(z[0] + 0.06, z[1], z[2] + 0.018);
    e.render(at, 7);
    std::swap(e.r.tiles[0], e.r.tiles[2]);
    e.engine->render(e.r);
    vision::Detection d = e.engine->detect();
    EXPECT_FALSE(d.verified[0] || d.verified[2]) << what;
    EXPECT_TRUE(d.verified[1]) << what;
    ASSERT_TRUE(all(d.found)) << what;
    as_whole(d, "swapped");
    // The same frame again twice: the jump is taken for a motion once (the prediction misses,
    // the detector finds them), then each is where it is predicted.
    for (int i = 0; i < 2; ++i) {
      e.engine->render(e.r);
      d = e.engine->detect();
      ASSERT_TRUE(all(d.found)) << what;
      as_whole(d, "swapped, then again");
    }
    EXPECT_TRUE(all(d.verified)) << what << ", swapped, then tracked";
    // The middle marker half hidden by a dark band: not verified, whatever the detector makes
    // of it.
    double x0 = 1e9, x1 = -1e9;
    for (const auto& c : e.r.tiles[1].corner) x0 = std::min(x0, c[0]), x1 = std::max(x1, c[0]);
    e.r.occluder_x0 = x0 - 2;
    e.r.occluder_x1 = (x0 + x1) / 2;
    e.engine->render(e.r);
    d = e.engine->detect();
    EXPECT_FALSE(d.verified[1]) << what << ": a half hidden marker";
    EXPECT_TRUE(d.verified[0] && d.verified[2]) << what << ": the others where predicted";
    as_whole(d, "half hidden");
    e.r.occluder_x0 = e.r.occluder_x1 = 0;
    const vision::RenderSettings base = e.r;
    // `base` until every marker is verified at its prediction; then the frame of `r`.
    const auto frame = [&](const vision::RenderSettings& r, const std::string& when) {
      e.r = base;
      for (int i = 0; i < 6; ++i) {
        e.engine->render(e.r);
        d = e.engine->detect();
        if (all(d.verified)) break;
      }
      ASSERT_TRUE(all(d.verified)) << what << ": before " << when;
      e.r = r;
      e.engine->render(e.r);
      d = e.engine->detect();
      as_whole(d, when);
    };
    // Marker 2 turned by 90 degrees in place (its corners cycled by one), mirrored: the same
    // quad, another code (the rotated one is the same id to the detector, its corners in
    // another order).
    vision::RenderSettings r = base;
    std::rotate(r.tiles[1].corner.begin(), r.tiles[1].corner.begin() + 1, r.tiles[1].corner.end());
    frame(r, "turned by 90 degrees");
    EXPECT_FALSE(d.verified[1]) << what << ": turned by 90 degrees";
    EXPECT_TRUE(d.verified[0] && d.verified[2]) << what << ": turned";
    r = base;
    std::swap(r.tiles[1].corner[0], r.tiles[1].corner[1]);
    std::swap(r.tiles[1].corner[2], r.tiles[1].corner[3]);
    frame(r, "mirrored");
    EXPECT_FALSE(d.verified[1]) << what << ": mirrored";
    EXPECT_TRUE(d.verified[0] && d.verified[2]) << what << ": mirrored";
    // A dark band narrower than a cell over marker 2, between two columns of cell centres:
    // whether verified or searched, the whole frame's result.
    r = base;
    double left = 1e9, right = -1e9;
    for (const auto& c : r.tiles[1].corner)
      left = std::min(left, c[0]), right = std::max(right, c[0]);
    const double cell = (right - left) / vision::tag_cells(e.cfg.family);
    r.occluder_x0 = left + 3 * cell - 0.2 * cell;
    r.occluder_x1 = left + 3 * cell + 0.2 * cell;
    frame(r, "a thin band between cell centres");
    EXPECT_TRUE(d.verified[0] && d.verified[2]) << what << ": a thin band";
    std::printf("[%s] marker 2 under a band of %.1f px (a cell %.1f px): %s\n", what.c_str(),
                0.4 * cell, cell, d.verified[1] ? "verified" : "not verified");
    // Marker 3 with its corners 6.5 px from the frame's right edge: too near for the
    // verification (which reads 8 px round them), only its window; three frames there, the
    // last predicted where it is.
    r = base;
    double most = -1e9;
    for (const auto& c : r.tiles[2].corner) most = std::max(most, c[0]);
    for (auto& c : r.tiles[2].corner) c[0] += e.cfg.intrinsics.width - 1 - 6.5 - most;
    frame(r, "at the edge");
    for (int i = 0; i < 2; ++i) {
      e.engine->render(e.r);
      d = e.engine->detect();
      as_whole(d, "at the edge, again");
    }
    EXPECT_TRUE(d.found[2]) << what << ": at the edge";
    EXPECT_FALSE(d.verified[2]) << what << ": at the edge";
    EXPECT_TRUE(d.verified[0] && d.verified[1]) << what << ": marker 3 at the edge";
    EXPECT_GE(d.searched, 1) << what << ": marker 3's window";
  }
}

// A second copy of a verified marker's id elsewhere in the image makes the id no measurement,
// as in the whole frame (docs/vision.md, "Tracking"), when a searched window sees the copy; when
// every marker verifies and no window is searched, the next whole frame finds it. The copy is
// printed on the backdrop (an image file twice the frame's width: with the camera's heading at
// -640 px it is out of view, at 0 in the gap between markers 1 and 2).
TEST(VisionTracking, ASecondCopyOfATrackedIdIsNoMeasurement) {
  std::array<vision::TileView, 3> tiles;
  {
    EngineAt probe("vision.toml", {});
    probe.render(probe.scene.initial.z(), 1);
    tiles = probe.r.tiles;
  }
  const auto centre = [](const vision::TileView& t) {
    double x = 0, y = 0;
    for (const auto& c : t.corner) x += c[0] / 4, y += c[1] / 4;
    return cv::Point2d(x, y);
  };
  const double side = std::hypot(tiles[1].corner[1][0] - tiles[1].corner[0][0],
                                 tiles[1].corner[1][1] - tiles[1].corner[0][1]);
  const cv::Point2d gap = (centre(tiles[0]) + centre(tiles[1])) / 2;
  // Marker 1's tag (id 0), 3 px a cell, on paper, in the gap.
  const vision::Family family = vision::Family::tag36h11;
  const int n = vision::tag_cells(family), cell = 3;
  ASSERT_GE(side, (n + 2) * cell) << "the gap is the side wide";
  std::vector<std::uint8_t> cells = vision::load_engine().tag_cells(family, 0);
  cv::Mat tag;
  cv::resize(cv::Mat(n, n, CV_8U, cells.data()), tag, cv::Size(n * cell, n * cell), 0, 0,
             cv::INTER_NEAREST);
  tag.convertTo(tag, CV_8U, (235 - 20) / 255.0, 20);
  cv::Mat backdrop(480, 1280, CV_8U, cv::Scalar(110));
  const int paper = (n + 2) * cell;
  const cv::Rect at(static_cast<int>(gap.x) - paper / 2, static_cast<int>(gap.y) - paper / 2, paper,
                    paper);
  backdrop(at).setTo(cv::Scalar(235));
  tag.copyTo(backdrop(cv::Rect(at.x + cell, at.y + cell, n * cell, n * cell)));
  const std::string png = ::testing::TempDir() + "vision_copy_backdrop.png";
  ASSERT_TRUE(cv::imwrite(png, backdrop));

  EngineAt e("vision.toml", {"vision.background=" + png, "vision.full_frame_every=4"});
  const auto frame = [&](const std::array<vision::TileView, 3>& t, bool copy) {
    e.r.tiles = t;
    e.r.pan_px = copy ? 0 : -640;
    e.engine->render(e.r);
    return e.engine->detect();
  };
  const auto as_whole = [&](const vision::Detection& d, const char* when) {
    expect_as_whole(*e.engine, d, when);
  };
  e.render(e.scene.initial.z(), 1);
  ASSERT_TRUE(frame(tiles, false).found[0]);
  vision::Detection d = frame(tiles, false);
  ASSERT_TRUE(d.tracked && d.verified[0] && d.verified[1] && d.verified[2]);
  // Marker 2 jumps down by half its side and back: its prediction misses by the side, and its
  // window (twice the jump wider) takes in the gap with the copy of marker 1's id.
  std::array<vision::TileView, 3> down = tiles;
  for (auto& c : down[1].corner) c[1] += 0.5 * side;
  d = frame(down, false);
  ASSERT_TRUE(d.found[0] && d.found[1] && d.found[2]);
  d = frame(tiles, true);
  EXPECT_TRUE(d.verified[0] && d.verified[2]) << "markers 1 and 3 where they were predicted";
  EXPECT_FALSE(d.verified[1]);
  EXPECT_EQ(d.searched, 1) << "marker 2's window";
  EXPECT_FALSE(d.found[0]) << "two of id 0: no measurement";
  EXPECT_TRUE(d.found[1] && d.found[2]);
  EXPECT_FALSE(d.tracked);
  as_whole(d, "a copy in a searched window");
  // Tracked again without the copy; then the copy appears while every marker verifies at its
  // prediction: no window is searched, and the whole frame due every 4 finds it.
  ASSERT_TRUE(frame(tiles, false).found[0]);
  ASSERT_TRUE(frame(tiles, false).tracked);
  int frames = 0;
  for (; frames < 4; ++frames) {
    d = frame(tiles, true);
    if (!d.tracked) break;
    EXPECT_TRUE(d.verified[0] && d.verified[1] && d.verified[2]) << frames;
    EXPECT_EQ(d.searched, 0) << frames;
    EXPECT_TRUE(d.found[0]) << frames << ": the copy is not looked for";
  }
  EXPECT_LT(frames, 4) << "a whole frame every 4";
  EXPECT_FALSE(d.found[0]) << "the whole frame's two of id 0";
  as_whole(d, "the whole frame after the copy appeared");
}

// The backdrop: the same room for the same seed, another for another; it turns with the
// camera; an image file is drawn behind the beacon.
TEST(VisionCamera, BackgroundIsDeterministicAndTurnsWithTheCamera) {
  const auto frame = [](const std::vector<std::string>& ov, double alpha) {
    EngineAt e("vision.toml", ov);
    Vec3 z = e.scene.initial.z();
    z[2] = alpha;
    e.render(z, 1);
    return cv::Mat(480, 640, CV_8U, const_cast<std::uint8_t*>(e.engine->frame())).clone();
  };
  const cv::Mat a = frame({"vision.background=texture"}, 0.25);
  EXPECT_EQ(cv::norm(a, frame({"vision.background=texture"}, 0.25), cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a, frame({"vision.background=texture", "sim.seed=7"}, 0.25), cv::NORM_L1),
            1e6);
  const cv::Mat flat = frame({}, 0.25);
  // Edges and corners: many more strong gradients than the flat room.
  const auto edges = [](const cv::Mat& m) {
    cv::Mat e;
    cv::Canny(m, e, 40, 120);
    return cv::countNonZero(e);
  };
  EXPECT_GT(edges(a), 5 * edges(flat));
  // Turned by 0.05 rad: the top rows (no beacon there) move by 0.05 fx = 16 px to the right.
  const cv::Mat b = frame({"vision.background=texture"}, 0.30);
  const cv::Rect top(100, 0, 400, 60);
  EXPECT_LT(cv::norm(a(top), b(top + cv::Point(16, 0)), cv::NORM_L1) / top.area(), 3.0);
  EXPECT_GT(cv::norm(a(top), b(top), cv::NORM_L1) / top.area(), 10.0);
  // An image file: a vertical ramp, seen in the top rows.
  cv::Mat ramp(600, 800, CV_8U);
  for (int r = 0; r < ramp.rows; ++r) ramp.row(r).setTo(cv::Scalar(40 + r / 4));
  const std::string png = ::testing::TempDir() + "vision_backdrop.png";
  ASSERT_TRUE(cv::imwrite(png, ramp));
  const cv::Mat f = frame({"vision.background=" + png, "vision.blur=0"}, 0.25);
  EXPECT_NEAR(f.at<std::uint8_t>(0, 320), 40 + 60 / 4, 2);
  EXPECT_NEAR(f.at<std::uint8_t>(479, 320), 40 + 539 / 4, 2);
}

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

void expect_refused(const std::string& args, const std::string& what) {
  const test::CmdRun r =
      panservo("sim --scene " + kScenes + "vision.toml --set sim.duration=0.1 " + args);
  EXPECT_EQ(r.status, 2) << args << "\n" << r.out;
  EXPECT_NE(r.out.find(what), std::string::npos) << args << "\n" << r.out;
}

TEST(VisionCli, BadInputIsRefusedNamingIt) {
  expect_refused("--set camera.calibration=no-such.yaml", "camera.calibration");
  expect_refused("--set camera.calibration=no-such.yaml", "cannot read the calibration file");
  const std::string bad = write_file("bad_calib.yaml", "%YAML:1.0\ncamera_matrix: [1, 2\n");
  expect_refused("--set camera.calibration=" + bad, "not an OpenCV calibration file");
  const std::string partial = write_file(
      "partial_calib.yaml",
      "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
      "  rows: 3\n  cols: 3\n  dt: d\n  data: [ 320., 0., 319.5, 0., 320., 239.5, 0., 0., 1. ]\n");
  expect_refused("--set camera.calibration=" + partial, "missing 'distortion_coefficients'");
  expect_refused("--set sensor.kind=camera --set sensor.source=no-such.avi", "sensor.source");
  const std::string not_video = write_file("not_a_video.avi", "this is not a video\n");
  expect_refused("--set sensor.kind=camera --set sensor.source=" + not_video,
                 "cannot open the video source");
  expect_refused("--set sensor.kind=camera", "needs sensor.source");
  // A device number, as docs/vision.md writes it (no camera here: it does not open), and one
  // too large for a device.
  expect_refused("--set sensor.kind=camera --set sensor.source=0", "the video source '0'");
  expect_refused("--set sensor.kind=camera --set sensor.source=99999999999999999999",
                 "sensor.source = '99999999999999999999': a device number is 0 to 9999");
  expect_refused("--set vision.family=36h12", "vision.family");
  expect_refused("--set vision.full_frame_every=0", "vision.full_frame_every = 0");
  expect_refused("--set vision.full_frame_every=-3", "vision.full_frame_every = -3");
  expect_refused("--set vision.background=no-such.png",
                 "vision.background = 'no-such.png': no-such.png: cannot read the file");
  const std::string text_png = write_file("not_an_image.png", "this is not an image\n");
  expect_refused("--set vision.background=" + text_png, "vision.background");
  expect_refused("--set vision.background=" + text_png, "not an image");
  const std::string small = ::testing::TempDir() + "small_backdrop.png";
  ASSERT_TRUE(cv::imwrite(small, cv::Mat(300, 400, CV_8U, cv::Scalar(90))));
  expect_refused("--set vision.background=" + small,
                 "the image is 400x300, smaller than the frame (640x480)");
  expect_refused("--set sensor.kind=camera --set sensor.source=" + not_video +
                     " --set vision.background=texture",
                 "only the synthetic camera draws a background");
  expect_refused("--set vision.id3=1", "vision.id3 = 1: the same id as vision.id2");
  expect_refused("--set vision.family=16h5 --set vision.id3=40", "has ids 0..29");
  expect_refused("--set vision.marker_size=1.5", "vision.marker_size");
  expect_refused("--set vision.record=" + ::testing::TempDir() + "no-such-dir/run.avi",
                 "vision.record");
  expect_refused(
      "--set sensor.kind=camera --set sensor.source=" + not_video + " --set vision.record=x.avi",
      "only the synthetic camera records");
  // In a file, with its line.
  std::ifstream in(kScenes + "vision.toml");
  std::stringstream text;
  text << in.rdbuf();
  std::string scene = text.str();
  scene.replace(scene.find("id2 = 1"), 7, "id2 = 0");
  const std::string dup = write_file("dup_ids.toml", scene);
  const test::CmdRun r = panservo("sim --scene " + dup);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("dup_ids.toml:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("vision.id2 = 0: the same id as vision.id1"), std::string::npos) << r.out;
}

// A good calibration file is taken: its intrinsics replace the pinhole of the field of view.
TEST(VisionCli, ReadsAnOpenCvCalibrationFile) {
  const std::string calib = write_file(
      "calib.yaml",
      "%YAML:1.0\n---\nimage_width: 800\nimage_height: 600\ncamera_matrix: !!opencv-matrix\n"
      "  rows: 3\n  cols: 3\n  dt: d\n  data: [ 400., 0., 399.5, 0., 400., 299.5, 0., 0., 1. ]\n"
      "distortion_coefficients: !!opencv-matrix\n  rows: 1\n  cols: 5\n  dt: d\n"
      "  data: [ -0.1, 0.01, 0., 0., 0. ]\n");
  const Scene s = vision_scene({"camera.calibration=" + calib});
  const vision::Intrinsics& k = vision::vision_config(s).intrinsics;
  EXPECT_EQ(k.width, 800);
  EXPECT_EQ(k.height, 600);
  EXPECT_DOUBLE_EQ(k.fx, 400.0);
  EXPECT_DOUBLE_EQ(k.dist[0], -0.1);
  // And a run with it sees the beacon (the synthetic lens is the calibrated one).
  Session run(vision_scene({"camera.calibration=" + calib, "sim.duration=2"}));
  run.run_to_end();
  EXPECT_EQ(run.runner().stats().invalid_ticks, 0);
}

// Reads a trace's columns by name.
std::vector<std::vector<double>> columns(const std::string& path,
                                         const std::vector<std::string>& names) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) head.push_back(h);
  std::vector<int> idx;
  for (const std::string& n : names)
    idx.push_back(static_cast<int>(std::find(head.begin(), head.end(), n) - head.begin()));
  std::vector<std::vector<double>> out(names.size());
  while (std::getline(in, line)) {
    std::vector<std::string> cell;
    std::stringstream ls(line);
    for (std::string v; std::getline(ls, v, ',');) cell.push_back(v);
    for (std::size_t i = 0; i < names.size(); ++i)
      out[i].push_back(idx[i] < static_cast<int>(cell.size()) ? std::stod(cell[idx[i]]) : NAN);
  }
  return out;
}

// The real camera's path end to end: a video the synthetic camera recorded, read back through
// sensor.kind = "camera", gives the synthetic run's y within the detection tolerance.
TEST(VisionCli, AVideoOfTheSyntheticCameraReadBackGivesTheSameY) {
  const std::string dir = ::testing::TempDir();
  const std::string video = dir + "vision_run.avi";
  const std::string base = "sim --scene " + kScenes + "vision.toml --set sim.duration=4 ";
  const test::CmdRun a =
      panservo(base + "--set vision.record=" + video + " --trace " + dir + "vision_synth.csv");
  ASSERT_EQ(a.status, 0) << a.out;
  const test::CmdRun b = panservo(base + "--set sensor.kind=camera --set sensor.source=" + video +
                                  " --trace " + dir + "vision_cam.csv");
  ASSERT_EQ(b.status, 0) << b.out;
  const auto sa = columns(dir + "vision_synth.csv", {"t", "y1", "y2", "y3", "valid"});
  const auto sb = columns(dir + "vision_cam.csv", {"t", "y1", "y2", "y3", "valid"});
  ASSERT_EQ(sa[0].size(), sb[0].size());
  ASSERT_GT(sa[0].size(), 300u);
  double worst = 0;
  for (std::size_t r = 0; r < sa[0].size(); ++r) {
    ASSERT_EQ(sa[4][r], 1) << "t = " << sa[0][r];
    ASSERT_EQ(sb[4][r], 1) << "t = " << sb[0][r];
    for (int i = 1; i <= 3; ++i) worst = std::max(worst, std::abs(sa[i][r] - sb[i][r]));
  }
  EXPECT_LT(worst, kTolerance);
  std::printf("video read back: largest |y_camera - y_synthetic| %.2e over %zu rows\n", worst,
              sa[0].size());
}

// The printed beacon: three markers of the scene's ids, to scale.
TEST(VisionCli, BoardIsPrintedToScale) {
  const std::string png = ::testing::TempDir() + "beacon.png";
  const test::CmdRun r =
      panservo("vision board --scene " + kScenes + "vision.toml --dpi 50 --out " + png);
  ASSERT_EQ(r.status, 0) << r.out;
  const cv::Mat img = cv::imread(png, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty());
  const double px_per_m = 50 / 0.0254;
  cv::Mat padded;
  cv::copyMakeBorder(img, padded, 20, 20, 20, 20, cv::BORDER_CONSTANT, cv::Scalar(255));
  // Read back with the AprilTag library (the detector panservo keeps).
  apriltag_family_t* fam = tag36h11_create();
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_detector_add_family(td, fam);
  image_u8_t im{padded.cols, padded.rows, static_cast<int32_t>(padded.step[0]), padded.data};
  zarray_t* z = apriltag_detector_detect(td, &im);
  std::vector<std::pair<int, double>> by_x;
  for (int i = 0; i < zarray_size(z); ++i) {
    apriltag_detection_t* det = nullptr;
    zarray_get(z, i, &det);
    by_x.emplace_back(det->id, det->c[0]);
    EXPECT_NEAR(std::hypot(det->p[1][0] - det->p[0][0], det->p[1][1] - det->p[0][1]),
                0.4 * px_per_m, 2.0)
        << "marker size";
  }
  apriltag_detections_destroy(z);
  apriltag_detector_destroy(td);
  tag36h11_destroy(fam);
  ASSERT_EQ(by_x.size(), 3u);
  std::sort(by_x.begin(), by_x.end(), [](auto& a, auto& b) { return a.second < b.second; });
  EXPECT_EQ(by_x[0].first, 0);
  EXPECT_EQ(by_x[1].first, 1);
  EXPECT_EQ(by_x[2].first, 2);
  EXPECT_NEAR(by_x[1].second - by_x[0].second, 1.0 * px_per_m, 2.0) << "feature spacing h";
  const std::string pdf = ::testing::TempDir() + "beacon.pdf";
  const test::CmdRun p = panservo("vision board --out " + pdf);
  ASSERT_EQ(p.status, 0) << p.out;
  const std::string text = test::slurp(pdf);
  EXPECT_EQ(text.rfind("%PDF-1.4", 0), 0u);
  EXPECT_NE(text.find("%%EOF"), std::string::npos);
  EXPECT_NE(text.find(" re f"), std::string::npos);
  EXPECT_EQ(panservo("vision board --out beacon.jpg").status, 2);
  // The default dpi gives a PNG of the 2.6 m board; a --dpi that does not is refused (exit 2)
  // with the most that fits, before anything is written.
  const std::string def = ::testing::TempDir() + "beacon_default.png";
  const test::CmdRun d = panservo("vision board --scene " + kScenes + "vision.toml --out " + def);
  ASSERT_EQ(d.status, 0) << d.out;
  const cv::Mat di = cv::imread(def, cv::IMREAD_GRAYSCALE);
  EXPECT_GT(di.cols, 20000);
  EXPECT_LE(di.cols, 30000);
  const std::string big = ::testing::TempDir() + "beacon_300.png";
  std::remove(big.c_str());
  const test::CmdRun b =
      panservo("vision board --scene " + kScenes + "vision.toml --dpi 300 --out " + big);
  EXPECT_EQ(b.status, 2) << b.out;
  EXPECT_NE(b.out.find("--dpi 300: the board would be 30709x7087 pixels"), std::string::npos)
      << b.out;
  EXPECT_NE(b.out.find("choose at most 293 dpi"), std::string::npos) << b.out;
  EXPECT_FALSE(std::ifstream(big).good());
}

// A recording that does not reach the disk whole (a 256 KiB tmpfs) fails the run (exit 1) naming
// it; not exit 0 with 5 of 150 frames.
TEST(VisionCli, ARecordingOnAFullDiskFailsTheRun) {
  const test::SmallFs small(::testing::TempDir() + "vision_small_fs", "256k");
  if (!small.mounted()) GTEST_SKIP() << small.kWhyNot;
  const std::string video = small.dir() + "/run.avi", trace = ::testing::TempDir() + "vr.csv";
  const test::CmdRun r = panservo("sim --scene " + kScenes +
                                  "vision.toml --set sim.duration=5 --set vision.record=" + video +
                                  " --trace " + trace);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("vision.record: the recording " + video + " was not written whole"),
            std::string::npos)
      << r.out;
  // The trace (on another disk) is whole.
  std::ifstream in(trace);
  std::string line, last;
  int rows = 0;
  while (std::getline(in, line)) last = line, ++rows;
  EXPECT_EQ(rows, 502) << last;
}

// The camera view: the frame with the detections drawn, valid or not.
TEST(VisionCli, FrameShowsTheDetections) {
  const std::string png = ::testing::TempDir() + "vision_frame.png";
  const test::CmdRun r =
      panservo("vision frame --scene " + kScenes + "vision.toml --at 1 --out " + png);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("3/3 markers, valid"), std::string::npos) << r.out;
  const cv::Mat img = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_EQ(img.cols, 640);
  ASSERT_EQ(img.rows, 480);
  // The outlines are drawn in green, which a grey camera image has none of.
  cv::Mat green;
  cv::inRange(img, cv::Scalar(0, 150, 0), cv::Scalar(120, 255, 120), green);
  EXPECT_GT(cv::countNonZero(green), 200);
  // In the occluded scene's first drop-out the frame is not valid, and says so.
  const test::CmdRun lost =
      panservo("vision frame --scene " + kScenes + "vision-occluded.toml --at 2.5 --out " + png);
  ASSERT_EQ(lost.status, 0) << lost.out;
  EXPECT_NE(lost.out.find("not valid"), std::string::npos) << lost.out;
  EXPECT_EQ(panservo("vision frame --out " + png).status, 2) << "the default scene has no camera";
}

}  // namespace
}  // namespace panservo
