// The sensor map c : Z -> Y (eq. 15, Section III), its inverse (eq. 16) and J = D(c^-1).
// Conventions: docs/model.md, "Conventions" and "Sensor map".
#pragma once

#include <array>
#include <cmath>

#include "panservo/core/types.hpp"

namespace panservo {

struct SensorModel {
  double h = 1.0;             // beacon half-spacing: features at world (s h, 0), s = -1, 0, +1
  double tan_half_fov = 1.0;  // tan(half field of view); 45 deg gives y = X / D

  static SensorModel from_degrees(double half_spacing, double half_fov_deg);
  bool operator==(const SensorModel&) const = default;  // every field (the level sets' cache)
};

// Camera-frame coordinates of the three features, s = -1, 0, +1 (eq. 15 then Section III):
// X along the image axis, D the depth along the optical axis. T is double or Jet.
template <class T>
struct FeatureFrame {
  std::array<T, 3> X, D;
  T cos_alpha, sin_alpha;  // of the pan angle, kept for the derivatives
};

template <class T>
FeatureFrame<T> feature_frame(const SensorModel& m, const T& p1, const T& p2, const T& alpha) {
  using std::cos;
  using std::sin;
  const T q1 = p1 * (1.0 / m.h), q2 = p2 * (1.0 / m.h);
  const T ca = cos(alpha), sa = sin(alpha);
  // (a, b, psi) = R(p, alpha), eq. 15; cos(psi) = cos(alpha), sin(psi) = -sin(alpha).
  const T a = -(q1 * ca) - q2 * sa;
  const T b = q1 * sa - q2 * ca;
  FeatureFrame<T> f;
  f.cos_alpha = ca;
  f.sin_alpha = sa;
  for (int i = 0; i < 3; ++i) {
    const double s = i - 1.0;
    f.X[i] = a + s * ca;
    f.D[i] = b - s * sa;
  }
  return f;
}

// y = c(z), valid wherever every depth is non-zero.
template <class T>
std::array<T, 3> sensor_map(const SensorModel& m, const T& p1, const T& p2, const T& alpha) {
  const FeatureFrame<T> f = feature_frame(m, p1, p2, alpha);
  std::array<T, 3> y;
  for (int i = 0; i < 3; ++i) y[i] = f.X[i] / (f.D[i] * m.tan_half_fov);
  return y;
}

Vec3 c(const SensorModel& m, const Vec3& z);
// Dc(z), analytic; the second from z's feature frame, already computed.
Mat3 Dc(const SensorModel& m, const Vec3& z);
Mat3 Dc(const SensorModel& m, const FeatureFrame<double>& f);

// c(z), Dc(z) and whether z is in V from one evaluation of the feature frame: the same values
// as c, Dc and in_visible_set (the ideal plant's measurement).
struct SensorEval {
  Vec3 y = Vec3::Zero();
  Mat3 Dc = Mat3::Zero();
  bool visible = false;
};
SensorEval c_with_Dc(const SensorModel& m, const Vec3& z);

// y in the open simplex I = {-1 < y1 < y2 < y3 < 1}.
bool in_image_simplex(const Vec3& y);
// z in V: every depth positive and c(z) in I.
bool in_visible_set(const SensorModel& m, const Vec3& z);

// z = c^-1(y), eq. 16 in the form that round-trips (docs/model.md, "Inverse sensor map").
Vec3 c_inv(const SensorModel& m, const Vec3& y);
// J(y) = D(c^-1)(y) = Dc(c^-1(y))^-1, so zdot = J(y) ydot.
Mat3 J(const SensorModel& m, const Vec3& y);

}  // namespace panservo
