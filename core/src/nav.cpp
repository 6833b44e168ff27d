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
  // |Pf| peaks in the thin layer along the faces of I nearest the goal, and its supremum is
  // reached on those faces. So search in image space, where V is the simplex I, through the
  // gaps g = (1 + y1, y2 - y1, y3 - y2) (the fourth, 1 - y3, is 2 - sum g): a grid of
  // geometrically spaced gaps from 1e-6 to 2 on each axis, refined by pattern search in
  // log(g) from the best grid points.
  auto pf2 = [&](const Vec3& lg) {
    const Vec3 g = lg.array().exp();
    if (g.sum() >= 2.0 - 1e-6) return -1.0;
    const Vec3 y(-1 + g[0], -1 + g[0] + g[1], -1 + g[0] + g[1] + g[2]);
    const NfEval e = phi_z(m, nf, c_inv(m, y));
    return e.inside ? e.grad.head<2>().squaredNorm() : -1.0;
  };
  constexpr int n = 40;
  const double lo = std::log(1e-6), hi = std::log(2.0), step = (hi - lo) / (n - 1);
  std::vector<std::pair<double, Vec3>> best;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3 lg(lo + i * step, lo + j * step, lo + k * step);
        const double v = pf2(lg);
        if (v > 0) best.emplace_back(v, lg);
      }
  const std::size_t keep = std::min<std::size_t>(8, best.size());
  std::partial_sort(best.begin(), best.begin() + keep, best.end(),
                    [](const auto& a, const auto& b) { return a.first > b.first; });
  double top = 0;
  for (std::size_t s = 0; s < keep; ++s) {
    Vec3 lg = best[s].second;
    double v = best[s].first;
    for (double h = step; h > 1e-4 * step;) {
      bool moved = false;
      for (int d = 0; d < 3; ++d)
        for (double sign : {-1.0, 1.0}) {
          Vec3 t = lg;
          t[d] = std::max(lo, t[d] + sign * h);
          const double vt = pf2(t);
          if (vt > v) {
            v = vt;
            lg = t;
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
