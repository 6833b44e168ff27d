#include "panservo/core/sensor.hpp"

#include <Eigen/LU>

namespace panservo {

double wrap_angle(double a) {
  double w = std::remainder(a, 2 * kPi);  // [-pi, pi]
  if (w <= -kPi) w += 2 * kPi;
  return w;
}

Vec3 BodyState::zdot() const {
  return {u1 * std::cos(theta), u1 * std::sin(theta), alphadot};
}

const char* to_string(Status s) {
  switch (s) {
    case Status::ok:
      return "ok";
    case Status::invalid_measurement:
      return "invalid_measurement";
    case Status::non_finite:
      return "non_finite";
    case Status::outside_visible:
      return "outside_visible";
  }
  return "unknown";
}

SensorModel SensorModel::from_degrees(double half_spacing, double half_fov_deg) {
  return {half_spacing, std::tan(half_fov_deg * kPi / 180.0)};
}

Vec3 c(const SensorModel& m, const Vec3& z) {
  const auto y = sensor_map(m, z[0], z[1], z[2]);
  return {y[0], y[1], y[2]};
}

Mat3 Dc(const SensorModel& m, const FeatureFrame<double>& f) {
  const double ca = f.cos_alpha, sa = f.sin_alpha;
  Mat3 d;
  for (int i = 0; i < 3; ++i) {
    // dX/dq = (-ca, -sa, D), dD/dq = (sa, -ca, -X) with q = p / h; y = X / (t D).
    const double X = f.X[i], D = f.D[i];
    const double k = 1.0 / (m.tan_half_fov * D * D);
    d(i, 0) = k * (-ca * D - X * sa) / m.h;
    d(i, 1) = k * (-sa * D + X * ca) / m.h;
    d(i, 2) = k * (D * D + X * X);
  }
  return d;
}

Mat3 Dc(const SensorModel& m, const Vec3& z) {
  return Dc(m, feature_frame(m, z[0], z[1], z[2]));
}

SensorEval c_with_Dc(const SensorModel& m, const Vec3& z) {
  const FeatureFrame<double> f = feature_frame(m, z[0], z[1], z[2]);
  SensorEval e;
  bool depths_positive = true;
  for (int i = 0; i < 3; ++i) {
    e.y[i] = f.X[i] / (f.D[i] * m.tan_half_fov);
    if (!(f.D[i] > 0)) depths_positive = false;
  }
  e.Dc = Dc(m, f);
  e.visible = depths_positive && in_image_simplex(e.y);
  return e;
}

bool in_image_simplex(const Vec3& y) {
  return -1 < y[0] && y[0] < y[1] && y[1] < y[2] && y[2] < 1;
}

bool in_visible_set(const SensorModel& m, const Vec3& z) {
  const FeatureFrame<double> f = feature_frame(m, z[0], z[1], z[2]);
  for (double D : f.D)
    if (!(D > 0)) return false;
  return in_image_simplex(c(m, z));
}

Vec3 c_inv(const SensorModel& m, const Vec3& y_in) {
  const Vec3 y = y_in * m.tan_half_fov;
  const Vec2 v(y[0] * y[1] + y[1] * y[2] - 2 * y[0] * y[2], -y[0] + 2 * y[1] - y[2]);
  const Vec2 v_perp(-v[1], v[0]);
  const Vec2 w = (y[2] - y[0]) * Vec2(y[1], 1.0);
  const Vec2 p = -(m.h / v.squaredNorm()) * Vec2(v.dot(w), v_perp.dot(w));
  return {p[0], p[1], -std::atan2(v[1], v[0])};
}

Mat3 J(const SensorModel& m, const Vec3& y) {
  return Dc(m, c_inv(m, y)).inverse();
}

}  // namespace panservo
