// The task view's transform between world metres and pixels (no GL needed).
#include <gtest/gtest.h>

#include "panservo/render/renderer.hpp"
#include "panservo/render/view.hpp"

namespace panservo::render {
namespace {

TEST(ViewTransform, CentreMapsToRectCentreAndAxesAreEqual) {
  const Rect r{100, 50, 400, 300};
  ViewTransform v;
  v.centre = {0.5, -2};
  v.m_per_px = 0.01;
  const Vec2 c = v.world_to_pixel(r, v.centre);
  EXPECT_DOUBLE_EQ(c.x(), 300);
  EXPECT_DOUBLE_EQ(c.y(), 200);
  // One metre right is 100 px right; one metre forward (world y) is 100 px up.
  EXPECT_DOUBLE_EQ(v.world_to_pixel(r, {1.5, -2}).x(), 400);
  EXPECT_DOUBLE_EQ(v.world_to_pixel(r, {0.5, -1}).y(), 100);
}

TEST(ViewTransform, RoundTrip) {
  const Rect r{13, 7, 640, 480};
  ViewTransform v;
  v.centre = {-0.3, -1.7};
  v.m_per_px = 0.0037;
  for (const Vec2& w : {Vec2(0, 0), Vec2(1, -3), Vec2(-2.5, 0.4)}) {
    const Vec2 back = v.pixel_to_world(r, v.world_to_pixel(r, w));
    EXPECT_NEAR(back.x(), w.x(), 1e-12);
    EXPECT_NEAR(back.y(), w.y(), 1e-12);
  }
}

TEST(ViewTransform, ZoomKeepsThePointUnderTheCursor) {
  const Rect r{0, 0, 800, 600};
  ViewTransform v;
  const Vec2 px(123, 456);
  const Vec2 before = v.pixel_to_world(r, px);
  v.zoom_about(r, px, 3.0);
  EXPECT_NEAR(v.m_per_px, 0.01 / 3, 1e-15);
  const Vec2 after = v.pixel_to_world(r, px);
  EXPECT_NEAR(after.x(), before.x(), 1e-12);
  EXPECT_NEAR(after.y(), before.y(), 1e-12);
}

TEST(ViewTransform, PanFollowsTheDrag) {
  const Rect r{0, 0, 800, 600};
  ViewTransform v;
  const Vec2 w(0.2, -1.1);
  const Vec2 p0 = v.world_to_pixel(r, w);
  v.pan_pixels({30, -12});
  const Vec2 p1 = v.world_to_pixel(r, w);
  EXPECT_NEAR(p1.x() - p0.x(), 30, 1e-9);
  EXPECT_NEAR(p1.y() - p0.y(), -12, 1e-9);
}

TEST(ViewTransform, FitShowsTheBox) {
  const Rect r{0, 0, 400, 200};
  const ViewTransform v = ViewTransform::fit(r, {-1, -3}, {1, 0}, 20);
  for (const Vec2& w : {Vec2(-1, -3), Vec2(1, 0)}) {
    const Vec2 p = v.world_to_pixel(r, w);
    EXPECT_GE(p.x(), 20 - 1e-9);
    EXPECT_LE(p.x(), 380 + 1e-9);
    EXPECT_GE(p.y(), 20 - 1e-9);
    EXPECT_LE(p.y(), 180 + 1e-9);
  }
}

}  // namespace
}  // namespace panservo::render
