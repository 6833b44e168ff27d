// Sensor map c, its inverse and J = D(c^-1): docs/model.md reference values, finite differences.
#include <gtest/gtest.h>

#include "panservo/core/sensor.hpp"
#include "util.hpp"

namespace panservo {
namespace {

using test::unit_sensor;

TEST(SensorMap, ReferenceValues) {
  const SensorModel m = unit_sensor();
  struct Row {
    Vec3 z, y;
  };
  const Row rows[] = {
      {{0, -2, 0}, {-0.5, 0, 0.5}},
      {{0.5, -3, 0.2}, {-0.269931093697, 0.034865439754, 0.382292455031}},
      {{-0.7, -2.5, -0.3}, {-0.445887759274, -0.026997853481, 0.306245436364}},
  };
  for (const Row& r : rows) {
    const Vec3 y = c(m, r.z);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(y[i], r.y[i], 1e-9 * std::max(1.0, std::abs(r.y[i])));
    EXPECT_TRUE(in_visible_set(m, r.z));
  }
}

TEST(SensorMap, HalfSpacingAndFieldOfViewScale) {
  // Positions enter divided by h; y divided by tan(half_fov).
  const SensorModel m = SensorModel::from_degrees(2.0, 30.0);
  const Vec3 y = c(m, {1.0, -6.0, 0.2});
  const Vec3 y1 = c(unit_sensor(), {0.5, -3.0, 0.2}) / std::tan(kPi / 6);
  EXPECT_LT((y - y1).norm(), 1e-12);
}

TEST(SensorMap, RoundTripAndJacobiansAtRandomPoints) {
  std::mt19937_64 rng(1);
  const SensorModel m = SensorModel::from_degrees(1.3, 40.0);
  for (int n = 0; n < 1000; ++n) {
    const Vec3 z = test::random_visible(rng, m);
    const Vec3 y = c(m, z);
    ASSERT_TRUE(in_image_simplex(y));
    const Vec3 back = c_inv(m, y);
    EXPECT_LT((back - z).norm(), 1e-9 * std::max(1.0, z.norm())) << z.transpose();

    // Dc and J = D(c^-1) against central differences.
    Mat3 dc_fd, j_fd;
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-6;
      const Vec3 dz = Vec3::Unit(k) * h;
      dc_fd.col(k) = (c(m, z + dz) - c(m, z - dz)) / (2 * h);
      const Vec3 dy = Vec3::Unit(k) * 1e-7;
      j_fd.col(k) = (c_inv(m, y + dy) - c_inv(m, y - dy)) / 2e-7;
    }
    const Mat3 dc = Dc(m, z), jac = J(m, y);
    EXPECT_LT((dc - dc_fd).norm(), 1e-6 * std::max(1.0, dc.norm())) << z.transpose();
    EXPECT_LT((jac - j_fd).norm(), 1e-5 * std::max(1.0, jac.norm())) << z.transpose();
    EXPECT_LT((jac * dc - Mat3::Identity()).norm(), 1e-9 * std::max(1.0, jac.norm()));
  }
}

TEST(SensorMap, CWithDcEqualsItsParts) {
  // One feature frame gives exactly what c, Dc and in_visible_set give, in V and outside it.
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-4, 4), ua(-kPi, kPi);
  const SensorModel m = SensorModel::from_degrees(1.3, 40.0);
  int visible = 0;
  for (int n = 0; n < 2000; ++n) {
    const Vec3 z = n % 2 ? test::random_visible(rng, m) : Vec3(u(rng), u(rng), ua(rng));
    const SensorEval e = c_with_Dc(m, z);
    EXPECT_EQ(e.y, c(m, z));
    EXPECT_EQ(e.Dc, Dc(m, z));
    EXPECT_EQ(e.visible, in_visible_set(m, z));
    visible += e.visible;
  }
  EXPECT_GT(visible, 1000);
}

TEST(SensorMap, VisibleSetEdges) {
  const SensorModel m = unit_sensor();
  EXPECT_FALSE(in_visible_set(m, {0, 2, kPi}));   // behind the beacon line: sees its back
  EXPECT_FALSE(in_visible_set(m, {0, -2, kPi}));  // looking away: features behind the camera
  EXPECT_FALSE(in_visible_set(m, {0, -0.9, 0}));  // too close: outer features outside the FOV
  EXPECT_FALSE(in_visible_set(m, {3, -2, 0}));    // beacon off to the side
  EXPECT_TRUE(in_visible_set(m, {3, -2, 0.98}));  // ... until the camera pans to it
  EXPECT_FALSE(in_image_simplex({-0.5, 0.5, 0.2}));
  EXPECT_FALSE(in_image_simplex({-1.0, 0.0, 0.5}));
}

TEST(SensorMap, WrapAngle) {
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_angle(-7.0), -7.0 + 2 * kPi, 1e-15);
}

}  // namespace
}  // namespace panservo
