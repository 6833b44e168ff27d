// Computed-pixel tests: markers land on the pixels the view transform says, and the contour
// drawn for a level l passes only through pixels where the core's phi is close to l.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "panservo/core/nav.hpp"
#include "panservo/core/params.hpp"
#include "panservo/render/polyline.hpp"
#include "panservo/render/style.hpp"
#include "render_test_util.hpp"

namespace panservo::render {
namespace {

using testing::reference_scene;
using testing::renderer;

constexpr int kW = 640, kH = 480;

// Channel-wise distance (0..255) between pixel (i, j) of a BGR image and colour c.
int colour_distance(const cv::Mat& img, const Vec2& px, const Color& c) {
  const int i = static_cast<int>(std::floor(px.x())), j = static_cast<int>(std::floor(px.y()));
  if (i < 0 || j < 0 || i >= img.cols || j >= img.rows) return 1000;
  const cv::Vec3b p = img.at<cv::Vec3b>(j, i);
  const int want[3] = {static_cast<int>(std::lround(c.b * 255)),
                       static_cast<int>(std::lround(c.g * 255)),
                       static_cast<int>(std::lround(c.r * 255))};
  int d = 0;
  for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(p[k] - want[k]));
  return d;
}

TaskViewOptions markers_only(const ViewTransform& v) {
  TaskViewOptions o;
  o.view = v;
  o.bands = o.contours = o.visible_boundary = o.fov = o.trajectory = o.axes = o.labels = false;
  o.terrain = false;
  return o;
}

cv::Mat draw_task(const Rect& r, const Snapshot& s, const TaskViewOptions& o) {
  Renderer& rd = renderer();
  Framebuffer fb(kW, kH);
  rd.begin_frame(kW, kH);
  draw(rd, r, s, o);
  rd.end_frame();
  return fb.read_bgr();
}

// The rectangle is offset inside the framebuffer so the test also covers Rect's origin.
const Rect kRect{40, 30, 560, 420};

int pixel_distance(const cv::Mat& a, const cv::Mat& b, const Vec2& px) {
  const int i = static_cast<int>(px.x()), j = static_cast<int>(px.y());
  const cv::Vec3b p = a.at<cv::Vec3b>(j, i), q = b.at<cv::Vec3b>(j, i);
  return std::max({std::abs(p[0] - q[0]), std::abs(p[1] - q[1]), std::abs(p[2] - q[2])});
}

std::vector<Vec2> square(const Vec2& c, double half) {
  return {c + Vec2(-half, -half), c + Vec2(half, -half), c + Vec2(half, half),
          c + Vec2(-half, half)};
}

TEST(Pixels, TerrainIsDrawnAndSlabsFollowTheirPoses) {
  Snapshot s = snapshot_of(reference_scene());
  s.terrain.patches.push_back({square({-0.8, -1.2}, 0.2), 0.1});
  s.terrain.slabs.push_back({square({0.8, -1.0}, 0.2), 0.8, 0.1, 2.0});
  s.terrain.obstacles.push_back({square({0.0, -0.6}, 0.1)});
  ViewTransform v;
  v.centre = {0.25, -1.2};
  v.m_per_px = 0.01;
  TaskViewOptions o = markers_only(v);
  const cv::Mat bare = draw_task(kRect, s, o);
  o.terrain = true;
  s.slab_poses = {Vec3::Zero()};
  const cv::Mat at_start = draw_task(kRect, s, o);
  s.slab_poses = {Vec3(0.5, -0.3, 0.0)};  // movable_pose: w -> R w + (x, y)
  const cv::Mat moved = draw_task(kRect, s, o);
  auto px = [&](const Vec2& w) { return v.world_to_pixel(kRect, w); };
  EXPECT_GT(pixel_distance(at_start, bare, px({-0.8, -1.2})), 20) << "patch not drawn";
  EXPECT_GT(pixel_distance(at_start, bare, px({0.0, -0.6})), 20) << "obstacle not drawn";
  EXPECT_GT(pixel_distance(at_start, bare, px({0.8, -1.0})), 20) << "slab not drawn";
  EXPECT_GT(pixel_distance(moved, bare, px({1.3, -1.3})), 20) << "slab not moved with its pose";
  EXPECT_LE(pixel_distance(moved, bare, px({0.8, -1.0})), 8) << "slab left behind";
}

TEST(Pixels, GoalBeaconAndRobotLandWhereTheTransformSays) {
  Snapshot s = snapshot_of(reference_scene({"goal.p=[0.3, -1.8]", "initial.theta=0.7"}));
  ViewTransform v;
  v.centre = {0.25, -1.75};
  v.m_per_px = 0.01;
  const cv::Mat img = draw_task(kRect, s, markers_only(v));

  const Vec2 goal = v.world_to_pixel(kRect, s.nf.z_goal.head<2>());
  EXPECT_LE(colour_distance(img, goal, style::kGoal), 8) << "goal at pixel " << goal.transpose();
  for (int i = 0; i < 3; ++i) {
    const Vec2 f = v.world_to_pixel(kRect, {(i - 1) * s.sensor.h, 0.0});
    EXPECT_LE(colour_distance(img, f, style::kFeature[i]), 8)
        << "feature " << i + 1 << " at pixel " << f.transpose();
  }
  // The robot: its camera at p, its body behind p, its nose ahead along theta, nothing beyond
  // its tail.
  const BodyState& x = s.current.x;
  const Vec2 p(x.p1, x.p2), fw(std::cos(x.theta), std::sin(x.theta));
  const double L = 0.34;  // body length at this zoom (34 px; at least 22 px)
  EXPECT_LE(colour_distance(img, v.world_to_pixel(kRect, p), style::kCamera), 8);
  const Vec2 axis(-std::sin(x.alpha), std::cos(x.alpha));
  const Vec2 inside = axis.dot(fw) > 0 ? Vec2(p - fw * (0.3 * L)) : Vec2(p + fw * (0.2 * L));
  EXPECT_LE(colour_distance(img, v.world_to_pixel(kRect, inside), style::kRobot), 8);
  EXPECT_LE(colour_distance(img, v.world_to_pixel(kRect, p + fw * (0.5 * L)), style::kRobot), 8);
  EXPECT_LE(colour_distance(img, v.world_to_pixel(kRect, p - fw * (0.7 * L)), style::kBackground),
            8);
}

TEST(Pixels, MarkersFollowPanAndZoom) {
  Snapshot s = snapshot_of(reference_scene());
  ViewTransform v;
  v.centre = {0, -2};
  v.m_per_px = 0.01;
  v.zoom_about(kRect, {330, 260}, 1.4);
  v.pan_pixels({-40, -25});
  const cv::Mat img = draw_task(kRect, s, markers_only(v));
  const Vec2 goal = v.world_to_pixel(kRect, s.nf.z_goal.head<2>());
  ASSERT_TRUE(kRect.contains(goal));
  EXPECT_LE(colour_distance(img, goal, style::kGoal), 8);
  const Vec2 cam = v.world_to_pixel(kRect, {s.current.x.p1, s.current.x.p2});
  ASSERT_TRUE(kRect.contains(cam));
  EXPECT_LE(colour_distance(img, cam, style::kCamera), 8);
}

// Draws only the contour of level l and checks every drawn pixel against the core's phi at
// the pixel's centre. Tolerance: the line is contour_width_px = 1.5 px wide and anti-aliased
// over one more pixel, so a covered pixel's centre lies within 1.5 px of the level curve:
// |phi - l| <= 1.5 px * |grad phi| * (m per px) + 1e-5 (the shader's single precision).
// Conversely, wherever phi crosses l between two horizontal neighbours inside V, one of them
// is drawn.
// With interactive_step = H > 1 (TaskViewOptions::interactive) the line follows the contour
// of sqrt(phi) interpolated bilinearly between samples H px apart, which lies within H / 2 px
// of the exact one where the field is smooth on the scale of a few samples: the tolerance
// becomes (1.5 + H / 2) px * |grad phi| * (m per px) + 1e-5, and a crossing must have a drawn
// pixel within H / 2 + 1 px of it.
void check_contour(const Scene& scene, Slice slice, double level, const ViewTransform& v,
                   int interactive_step = 1) {
  Snapshot s = testing::run_to(scene, 1.0);
  TaskViewOptions o = markers_only(v);
  o.contours = true;
  o.slice = slice;
  o.levels = {level};
  o.interactive = interactive_step > 1;
  o.interactive_step_px = interactive_step;
  const double slack_px = interactive_step > 1 ? 0.5 * interactive_step : 0.0;
  const int reach = interactive_step > 1 ? static_cast<int>(std::ceil(slack_px)) + 1 : 0;
  // Move the robot out of view; the goal and beacon markers are skipped below.
  s.current.x.p1 = 100;
  const cv::Mat img = draw_task(kRect, s, o);
  const Vec2 goal_px = v.world_to_pixel(kRect, s.nf.z_goal.head<2>());
  const double alpha = slice_alpha(s, slice);
  int covered = 0, bad = 0, crossings = 0, missed = 0;
  for (int j = static_cast<int>(kRect.y) + 2; j < kRect.y + kRect.h - 2; ++j) {
    for (int i = static_cast<int>(kRect.x) + 2; i < kRect.x + kRect.w - 2; ++i) {
      const Vec2 w = v.pixel_to_world(kRect, {i + 0.5, j + 0.5});
      // Skip the beacon bar and features (y = 0 row) drawn over everything.
      if (std::abs(w.y()) < 12 * v.m_per_px) continue;
      if ((Vec2(i + 0.5, j + 0.5) - goal_px).norm() < 32) continue;
      const cv::Vec3b px = img.at<cv::Vec3b>(j, i);
      const bool dark = px[2] < 150;  // background 249, line 38 at full coverage
      const Vec3 z(w.x(), w.y(), alpha);
      const NfEval e = phi_z(s.sensor, s.nf, z);
      if (dark) {
        ++covered;
        const double tol = (1.5 + slack_px) * e.grad.head<2>().norm() * v.m_per_px + 1e-5;
        if (!(std::abs(e.phi - level) <= tol)) {
          ++bad;
          ADD_FAILURE() << "pixel (" << i << ", " << j << ") drawn, phi " << e.phi << " level "
                        << level << " tolerance " << tol;
          if (bad > 5) return;
        }
      }
      const Vec2 w2 = v.pixel_to_world(kRect, {i + 1.5, j + 0.5});
      const NfEval e2 = phi_z(s.sensor, s.nf, Vec3(w2.x(), w2.y(), alpha));
      if (e.inside && e2.inside && (e.phi - level) * (e2.phi - level) < 0) {
        ++crossings;
        bool near = false;
        for (int k = i - reach; k <= i + 1 + reach && !near; ++k)
          near = k >= 0 && k < img.cols && img.at<cv::Vec3b>(j, k)[2] < 150;
        if (!near) ++missed;
      }
    }
  }
  EXPECT_GT(covered, 200) << "the contour of level " << level << " is hardly drawn";
  EXPECT_GT(crossings, 50);
  EXPECT_EQ(missed, 0) << "of " << crossings << " crossings of level " << level;
}

TEST(Contours, Eq18LevelsPassThroughPixelsOfThatPhi) {
  ViewTransform v;
  v.centre = {0, -2.2};
  v.m_per_px = 0.009;
  for (double l : {0.2, 0.4, 0.7}) check_contour(reference_scene(), Slice::goal, l, v);
}

TEST(Contours, KrAndCameraSliceAndDeepZoom) {
  ViewTransform v;
  v.centre = {0.1, -2.3};
  v.m_per_px = 0.006;
  check_contour(reference_scene({"nf.kind=\"kr\""}), Slice::camera, 0.8, v);
  // Near the goal at 0.2 mm per pixel: still smooth, no stair-steps.
  ViewTransform z;
  z.centre = {0.01, -2.005};
  z.m_per_px = 0.0002;
  check_contour(reference_scene(), Slice::goal, 1e-4, z);
}

// The shader's phi is the C++ NF's for every entry of the table that affects the NF: each
// is moved off its default in turn and the drawn contour is checked against phi_z (core nav)
// at every pixel of the rectangle, on the camera slice (where the goal's alpha and its weight
// matter). An NF entry the shader does not take fails here.
TEST(Contours, EveryNfEntryOfTheTableReachesTheShader) {
  ViewTransform v;
  v.centre = {0, -2.2};
  v.m_per_px = 0.009;
  int checked = 0;
  for (const Param<SceneConfig>& p : core_params()) {
    const ParamInfo& i = p.info;
    if (!(i.affects & kAffectsNf) || !i.scalar()) continue;
    std::string value;
    if (i.type == ParamType::choice) {
      value = "\"" + std::string(i.choices[i.def == 0 ? 1 : 0]) + "\"";
    } else {
      const double x = i.def == 0 ? 0.1 : i.def * 1.5;
      ASSERT_TRUE(i.check(x).empty()) << i.key;
      value = std::to_string(x);
    }
    SCOPED_TRACE(std::string(i.key) + "=" + value);
    check_contour(reference_scene({std::string(i.key) + "=" + value}), Slice::camera, 0.4, v);
    ++checked;
  }
  EXPECT_GE(checked, 5);  // goal.alpha, nf.kind, nf.eps, nf.k, nf.alpha_weight
}

// The interactive mode (phi every 3 px, interpolated) keeps the contours on their levels
// within the coarser grid's tolerance, on both NF kinds, the camera slice and a deep zoom.
TEST(Contours, InteractiveModeStaysWithinTheCoarseGridTolerance) {
  ViewTransform v;
  v.centre = {0, -2.2};
  v.m_per_px = 0.009;
  for (double l : {0.2, 0.4, 0.7}) check_contour(reference_scene(), Slice::goal, l, v, 3);
  ViewTransform c;
  c.centre = {0.1, -2.3};
  c.m_per_px = 0.006;
  check_contour(reference_scene({"nf.kind=\"kr\""}), Slice::camera, 0.8, c, 3);
  ViewTransform z;
  z.centre = {0.01, -2.005};
  z.m_per_px = 0.0002;
  check_contour(reference_scene(), Slice::goal, 1e-4, z, 3);
}

// The interactive layer looks like the full one: bands, contours and boundary in place.
TEST(Pixels, InteractiveTaskViewMatchesTheFullOne) {
  Snapshot s = testing::run_to(reference_scene(), 3.0);
  s.nf.eps = 0.0123;  // parameters no other test draws: the interactive layer is evaluated
  TaskViewOptions o;
  o.view = default_view(kRect, s);
  o.interactive = true;
  const cv::Mat inter = draw_task(kRect, s, o);
  o.interactive = false;
  const cv::Mat full = draw_task(kRect, s, o);
  cv::Mat diff;
  cv::absdiff(full, inter, diff);
  std::vector<cv::Mat> ch;
  cv::split(diff, ch);
  const cv::Mat bad = cv::max(cv::max(ch[0], ch[1]), ch[2]) > 40;
  const double fraction = cv::countNonZero(bad) / static_cast<double>(bad.total());
  EXPECT_LT(fraction, 0.005) << fraction * 100 << "% of pixels differ by more than 40 levels";
}

// The reference scene's task view panned by `pan` pixels (a view of its own, so that no other
// test's level-set cache entry serves it), drawn once into a new frame.
TaskViewOptions drawn_own_view(Renderer& rd, const Snapshot& s, const Vec2& pan) {
  TaskViewOptions o;
  o.view = default_view(kRect, s);
  o.view.pan_pixels(pan);
  rd.begin_frame(kW, kH);
  draw(rd, kRect, s, o);
  return o;
}

TEST(Pixels, InteractiveLayersAreNotCachedAndAFullOneIsMadeOnceAfterTheDrag) {
  Renderer& rd = renderer();
  Framebuffer fb(kW, kH);
  Snapshot s = snapshot_of(reference_scene());
  TaskViewOptions o = drawn_own_view(rd, s, {7, 3});
  const long e0 = rd.level_set_evaluations();
  o.interactive = true;
  draw(rd, kRect, s, o);  // the drag has not moved anything yet: the full entry serves
  EXPECT_EQ(rd.level_set_evaluations(), e0);
  for (int i = 0; i < 3; ++i) {
    s.nf.eps = 0.02 + 0.01 * i;
    draw(rd, kRect, s, o);  // evaluated on the coarse grid, not cached
    draw(rd, kRect, s, o);
  }
  EXPECT_EQ(rd.level_set_evaluations(), e0 + 6);
  o.interactive = false;  // the drag ended: one full evaluation, then the cache
  draw(rd, kRect, s, o);
  draw(rd, kRect, s, o);
  EXPECT_EQ(rd.level_set_evaluations(), e0 + 7);
  rd.end_frame();
}

TEST(Pixels, ImageViewFeaturesLandOnTheImageLine) {
  const Snapshot s = testing::run_to(reference_scene(), 1.5);
  const Rect r{20, 10, 600, 260};
  Renderer& rd = renderer();
  Framebuffer fb(kW, kH);
  rd.begin_frame(kW, kH);
  ImageViewOptions o;
  o.labels = false;
  o.history = false;
  draw(rd, r, s, o);
  rd.end_frame();
  const cv::Mat img = fb.read_bgr();
  const Vec3 y = c(s.sensor, s.current.x.z());
  for (int i = 0; i < 3; ++i) {
    const Vec2 px(image_x_to_pixel(r, y[i]), image_line_row(r) - 3);
    EXPECT_LE(colour_distance(img, px, style::kFeature[i]), 8) << "y" << i + 1 << " = " << y[i];
  }
}

TEST(Pixels, LevelSetsAreCachedUntilAParameterOrTheViewMoves) {
  Renderer& rd = renderer();
  Framebuffer fb(kW, kH);
  Snapshot s = snapshot_of(reference_scene());
  TaskViewOptions o = drawn_own_view(rd, s, {-5, 11});  // the first draw evaluates
  const long n0 = rd.level_set_updates(), e0 = rd.level_set_evaluations();
  draw(rd, kRect, s, o);  // nothing moved: copied from the cache
  EXPECT_EQ(rd.level_set_evaluations(), e0);
  o.view.pan_pixels({10, 0});
  draw(rd, kRect, s, o);  // the view moved: evaluated again, parameters kept
  EXPECT_EQ(rd.level_set_evaluations(), e0 + 1);
  EXPECT_EQ(rd.level_set_updates(), n0);
  s.nf.eps = 0.05;
  draw(rd, kRect, s, o);
  EXPECT_EQ(rd.level_set_updates(), n0 + 1);
  rd.end_frame();
}

TEST(Headless, BadFramebufferSizesAreRefused) {
  renderer();
  EXPECT_THROW(Framebuffer(0, 10), HeadlessError);
  EXPECT_THROW(Framebuffer(10, -1), HeadlessError);
  EXPECT_THROW(Framebuffer(1 << 20, 10), HeadlessError);
}

}  // namespace
}  // namespace panservo::render

namespace panservo::render {
namespace {

// Distance from p to the segment a-b.
double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double s = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0;
  return (p - (a + s * d)).norm();
}

// Every left-out point within tol of the kept segment that spans it; kept points in order.
void expect_within(const std::vector<Vec2>& pts, const std::vector<Vec2>& kept, double tol) {
  ASSERT_GE(kept.size(), std::min<std::size_t>(pts.size(), 2));
  EXPECT_EQ(kept.front(), pts.front());
  EXPECT_EQ(kept.back(), pts.back());
  std::size_t k = 0;  // kept[k] is pts[i] or the kept point before it
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (k + 1 < kept.size() && pts[i] == kept[k + 1]) {
      ++k;
      continue;
    }
    if (pts[i] == kept[k]) continue;
    ASSERT_LT(k + 1, kept.size()) << "point " << i << " after the last kept point";
    EXPECT_LE(segment_distance(pts[i], kept[k], kept[k + 1]), tol + 1e-12) << "point " << i;
  }
  EXPECT_EQ(k + 1, kept.size()) << "kept points that are not among pts, in order";
}

TEST(Polyline, LeftOutPointsLieWithinTheToleranceOfTheDrawnSegments) {
  // A smooth curve every pixel, a noisy one, one that turns back on itself, and a circle.
  std::vector<std::vector<Vec2>> curves(4);
  for (int i = 0; i <= 600; ++i) {
    const double x = i;
    curves[0].emplace_back(x, 200 + 150 * std::exp(-x / 150) * std::cos(x / 40));
    curves[1].emplace_back(x, 200 + 3 * std::sin(1.7 * x) + ((i * 7919) % 13) * 0.1);
    curves[2].emplace_back(300 + 200 * std::sin(x / 100), 0.3 * x);
    curves[3].emplace_back(300 + 100 * std::cos(x / 600 * 2 * kPi),
                           300 + 100 * std::sin(x / 600 * 2 * kPi));
  }
  std::size_t kept_smooth = 0;
  for (const auto& c : curves) {
    const std::vector<Vec2> k = simplified(c, 0.2);
    expect_within(c, k, 0.2);
    if (&c == &curves[0]) kept_smooth = k.size();
  }
  EXPECT_LT(kept_smooth, curves[0].size() / 4);  // a smooth curve is mostly straight at 1 px
  // A curve that goes out and back along a line keeps its turning point.
  const std::vector<Vec2> back{{0, 0}, {5, 0}, {10, 0}, {5, 0.01}, {0, 0.02}};
  const std::vector<Vec2> kb = simplified(back, 0.2);
  expect_within(back, kb, 0.2);
  EXPECT_NE(std::find(kb.begin(), kb.end(), Vec2(10, 0)), kb.end());
  // A point that is not finite keeps its neighbours: no chord is drawn across it.
  const double nan = std::nan("");
  const std::vector<Vec2> gap{{0, 0}, {1, 0}, {2, 0}, {nan, nan}, {4, 0}, {5, 0}, {6, 0}};
  const std::vector<Vec2> kg = simplified(gap, 0.2);
  const auto at = std::find_if(kg.begin(), kg.end(), [](const Vec2& p) { return !p.allFinite(); });
  ASSERT_NE(at, kg.end());
  ASSERT_TRUE(at != kg.begin() && at + 1 != kg.end());
  EXPECT_EQ(*(at - 1), Vec2(2, 0));
  EXPECT_EQ(*(at + 1), Vec2(4, 0));
  EXPECT_EQ(kg.front(), Vec2(0, 0));
  EXPECT_EQ(kg.back(), Vec2(6, 0));
  EXPECT_EQ(kg.size(), 5u);  // the straight runs on either side are one chord each
  EXPECT_EQ(simplified({{1, 2}}, 0.2).size(), 1u);
  EXPECT_TRUE(simplified({}, 0.2).empty());
}

}  // namespace
}  // namespace panservo::render
