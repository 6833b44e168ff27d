// Navigation functions on the visible set (Section III-A; docs/model.md, "Navigation functions").
#pragma once

#include <array>

#include "panservo/core/jet.hpp"
#include "panservo/core/sensor.hpp"

namespace panservo {

enum class NfKind : std::uint8_t {
  eq18,  // the paper's construction, eq. 18 (scene nf.kind = "new")
  kr,    // Koditschek-Rimon, eq. 17 (scene nf.kind = "kr")
};

struct NfParams {
  NfKind kind = NfKind::eq18;
  double eps = 0.1;             // eq. 18
  double k = 2.0;               // eq. 17
  double alpha_weight = 1.0;    // w_alpha in gamma
  Vec3 z_goal{0.0, -2.0, 0.0};  // z0 = (p1*, p2*, alpha*)
};

// sigma(x) = x / (1 + x).
inline double sigma(double x) {
  return x / (1 + x);
}
inline Jet sigma(const Jet& x) {
  const double r = 1.0 / (1.0 + x.v);
  return chain(x, x.v * r, r * r, -2 * r * r * r);
}

// Image-space obstacle function: the product of the four faces of I.
template <class T>
T beta(const std::array<T, 3>& y) {
  return (1.0 + y[0]) * (y[1] - y[0]) * (y[2] - y[1]) * (1.0 - y[2]);
}

// Goal function gamma at z.
template <class T>
T gamma(const NfParams& nf, const T& p1, const T& p2, const T& alpha) {
  const T d1 = p1 - nf.z_goal[0], d2 = p2 - nf.z_goal[1], d3 = alpha - nf.z_goal[2];
  return 0.5 * (d1 * d1 + d2 * d2 + nf.alpha_weight * (d3 * d3));
}

// x^e for x >= 0, e >= 1, with the derivatives' limits at x = 0.
inline double pow_nonneg(double x, double e) {
  return std::pow(x, e);
}
inline Jet pow_nonneg(const Jet& x, double e) {
  if (x.v > 0) return pow(x, e);
  if (e == 1) return x;
  return chain(x, 0.0, 0.0, e == 2 ? 2.0 : 0.0);
}

// phi from gamma and beta (beta > 0): eq. 18, or eq. 17 in the algebraically equal form
// sigma(gamma^k / beta)^(1/k) = gamma / (gamma^k + beta)^(1/k), which stays smooth at the goal.
template <class T>
T phi_of(const NfParams& nf, const T& g, const T& b) {
  using std::pow;
  if (nf.kind == NfKind::kr) return g / pow(pow_nonneg(g, nf.k) + b, 1.0 / nf.k);
  return sigma(g / sigma(b * (1.0 / nf.eps)));
}

// phi_z(z) = phi(c(z)) with its exact task-space gradient and Hessian, by the chain rule
// through c, beta, gamma and eq. 17 or 18 written out (nav.cpp).
// Outside V, phi = 1 and the derivatives are zero (the formulas mean nothing there).
struct NfEval {
  double phi = 1;
  Vec3 grad = Vec3::Zero();
  Mat3 hess = Mat3::Zero();
  double beta = 0;
  bool inside = false;
};
NfEval phi_z(const SensorModel& m, const NfParams& nf, const Vec3& z);
// The same from z's feature frame, already computed.
NfEval phi_z(const SensorModel& m, const NfParams& nf, const Vec3& z,
             const FeatureFrame<double>& f);
// Value only (level sets); 1 outside V.
double phi_z_value(const SensorModel& m, const NfParams& nf, const Vec3& z);

// Upsilon2 = sup over V of |Pf|^2 (Proposition 1): the largest value found from seeds along the
// faces of I, around the goal and where rays from the goal leave V, refined by compass search
// (docs/controller.md, "Upsilon2"). It is a value of |Pf|^2 at a point of V, so never above the
// supremum.
double estimate_upsilon2(const SensorModel& m, const NfParams& nf);

}  // namespace panservo
