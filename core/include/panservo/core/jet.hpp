// Second-order forward-mode automatic differentiation in three variables: a value with its
// exact gradient and Hessian. The templates of sensor.hpp and nav.hpp accept it; the tests use
// it as the reference for phi_z's analytic gradient and Hessian (nav.cpp).
#pragma once

#include <cmath>

#include "panservo/core/types.hpp"

namespace panservo {

struct Jet {
  double v = 0;
  Vec3 g = Vec3::Zero();
  Mat3 H = Mat3::Zero();

  Jet() = default;
  Jet(double value) : v(value) {}  // NOLINT: constants promote implicitly
  Jet(double value, const Vec3& grad, const Mat3& hess) : v(value), g(grad), H(hess) {}
  // The i-th independent variable with value x.
  static Jet variable(double x, int i) {
    Jet j(x);
    j.g[i] = 1;
    return j;
  }
};

// Composition with a scalar function f at a: f(a), f'(a), f''(a).
inline Jet chain(const Jet& a, double f, double df, double d2f) {
  return {f, df * a.g, df * a.H + d2f * (a.g * a.g.transpose())};
}

inline Jet operator+(const Jet& a, const Jet& b) {
  return {a.v + b.v, a.g + b.g, a.H + b.H};
}
inline Jet operator-(const Jet& a, const Jet& b) {
  return {a.v - b.v, a.g - b.g, a.H - b.H};
}
inline Jet operator-(const Jet& a) {
  return {-a.v, -a.g, -a.H};
}
inline Jet operator+(const Jet& a, double b) {
  return {a.v + b, a.g, a.H};
}
inline Jet operator+(double a, const Jet& b) {
  return b + a;
}
inline Jet operator-(const Jet& a, double b) {
  return {a.v - b, a.g, a.H};
}
inline Jet operator-(double a, const Jet& b) {
  return {a - b.v, -b.g, -b.H};
}
inline Jet operator*(const Jet& a, double b) {
  return {a.v * b, a.g * b, a.H * b};
}
inline Jet operator*(double a, const Jet& b) {
  return b * a;
}
inline Jet operator*(const Jet& a, const Jet& b) {
  const Mat3 gg = a.g * b.g.transpose();
  return {a.v * b.v, a.v * b.g + b.v * a.g, a.v * b.H + b.v * a.H + gg + gg.transpose()};
}
inline Jet inverse(const Jet& b) {
  const double r = 1.0 / b.v;
  return chain(b, r, -r * r, 2 * r * r * r);
}
inline Jet operator/(const Jet& a, const Jet& b) {
  return a * inverse(b);
}
inline Jet operator/(const Jet& a, double b) {
  return a * (1.0 / b);
}
inline Jet operator/(double a, const Jet& b) {
  return a * inverse(b);
}

inline Jet sin(const Jet& a) {
  const double s = std::sin(a.v);
  return chain(a, s, std::cos(a.v), -s);
}
inline Jet cos(const Jet& a) {
  const double c = std::cos(a.v);
  return chain(a, c, -std::sin(a.v), -c);
}
// a^e for a > 0 (or a >= 0 with e >= 2).
inline Jet pow(const Jet& a, double e) {
  return chain(a, std::pow(a.v, e), e * std::pow(a.v, e - 1), e * (e - 1) * std::pow(a.v, e - 2));
}

inline double value_of(double x) {
  return x;
}
inline double value_of(const Jet& x) {
  return x.v;
}

}  // namespace panservo
