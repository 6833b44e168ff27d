#include "panservo/core/nav.hpp"

#include <algorithm>
#include <vector>

namespace panservo {

namespace {

// Depths positive and y in I, from the double-precision feature frame.
bool visible(const SensorModel& m, const Vec3& z, std::array<double, 3>* y_out) {
  const FeatureFrame<double> f = feature_frame(m, z[0], z[1], z[2]);
  std::array<double, 3> y;
  for (int i = 0; i < 3; ++i) {
    if (!(f.D[i] > 0)) return false;
    y[i] = f.X[i] / (f.D[i] * m.tan_half_fov);
  }
  if (!in_image_simplex(Vec3(y[0], y[1], y[2]))) return false;
  if (y_out) *y_out = y;
  return true;
}

}  // namespace

NfEval phi_z(const SensorModel& m, const NfParams& nf, const Vec3& z) {
  NfEval r;
  if (!visible(m, z, nullptr)) return r;
  const Jet p1 = Jet::variable(z[0], 0), p2 = Jet::variable(z[1], 1), al = Jet::variable(z[2], 2);
  const Jet b = beta(sensor_map(m, p1, p2, al));
  const Jet phi = phi_of(nf, gamma(nf, p1, p2, al), b);
  r.phi = phi.v;
  r.grad = phi.g;
  r.hess = phi.H;
  r.beta = b.v;
  r.inside = true;
  return r;
}

double phi_z_value(const SensorModel& m, const NfParams& nf, const Vec3& z) {
  std::array<double, 3> y;
  if (!visible(m, z, &y)) return 1.0;
  return phi_of(nf, gamma(nf, z[0], z[1], z[2]), beta(y));
}

double estimate_upsilon2(const SensorModel& m, const NfParams& nf) {
  auto pf2 = [&](const Vec3& z) {
    const NfEval e = phi_z(m, nf, z);
    return e.inside ? e.grad.head<2>().squaredNorm() : -1.0;
  };
  // Grid over a box that holds the part of V where |Pf| is not negligible: |p| up to
  // R = max(8 h, 2 |p*| + 2 h) behind the beacon line, pan within +-3 pi / 4.
  const double R = std::max(8.0 * m.h, 2.0 * nf.z_goal.head<2>().norm() + 2.0 * m.h);
  constexpr int n = 40;
  const Vec3 lo(-R, -R, -0.75 * kPi), hi(R, 0.0, 0.75 * kPi);
  const Vec3 step = (hi - lo) / n;
  std::vector<std::pair<double, Vec3>> best;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k <= n; ++k) {
        const Vec3 z = lo + Vec3(i * step[0], j * step[1], k * step[2]);
        const double v = pf2(z);
        if (v > 0) best.emplace_back(v, z);
      }
  const std::size_t keep = std::min<std::size_t>(8, best.size());
  std::partial_sort(best.begin(), best.begin() + keep, best.end(),
                    [](const auto& a, const auto& b) { return a.first > b.first; });
  double top = 0;
  // Pattern search from the best grid points, halving the step down to 1e-6 of a cell.
  for (std::size_t s = 0; s < keep; ++s) {
    Vec3 z = best[s].second;
    double v = best[s].first;
    Vec3 h = step;
    while (h[0] > 1e-6 * step[0]) {
      bool moved = false;
      for (int d = 0; d < 3; ++d)
        for (double sign : {-1.0, 1.0}) {
          Vec3 t = z;
          t[d] += sign * h[d];
          const double vt = pf2(t);
          if (vt > v) {
            v = vt;
            z = t;
            moved = true;
          }
        }
      if (!moved) h *= 0.5;
    }
    top = std::max(top, v);
  }
  return top;
}

}  // namespace panservo
