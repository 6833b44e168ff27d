// Shared helpers of the core tests.
#pragma once

#include <random>

#include "panservo/core/nav.hpp"

namespace panservo::test {

inline SensorModel unit_sensor() {
  return SensorModel::from_degrees(1.0, 45.0);
}

inline NfParams reference_nf(NfKind kind = NfKind::eq18) {
  NfParams nf;
  nf.kind = kind;
  nf.eps = 0.1;
  nf.k = 2;
  nf.z_goal = {0, -2, 0};
  return nf;
}

// Uniform random points of V (rejection sampling over a box around the beacon).
inline Vec3 random_visible(std::mt19937_64& rng, const SensorModel& m, double r = 5.0) {
  std::uniform_real_distribution<double> u1(-r, r), u2(-r, -0.3), ua(-1.2, 1.2);
  for (;;) {
    const Vec3 z(u1(rng), u2(rng), ua(rng));
    if (in_visible_set(m, z)) return z;
  }
}

// Relative error with an absolute floor of 1 for small values.
inline double rel(double a, double b) {
  return std::abs(a - b) / std::max(1.0, std::abs(b));
}

}  // namespace panservo::test
