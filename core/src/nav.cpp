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

// phi = F(gamma, beta) (eq. 17 or 18) with its partial derivatives up to second order.
struct PhiPartials {
  double g, b, gg, gb, bb;
};

PhiPartials phi_partials(const NfParams& nf, double g, double b) {
  if (nf.kind == NfKind::kr) {
    // Eq. 17 as phi = gamma Q with Q = P^(-1/k), P = gamma^k + beta; gamma^k as pow_nonneg.
    const double k = nf.k;
    double P_g = 0, P_gg = 0;
    if (g > 0) {
      P_g = k * std::pow(g, k - 1);
      P_gg = k * (k - 1) * std::pow(g, k - 2);
    } else if (k == 1) {
      P_g = 1;
    } else if (k == 2) {
      P_gg = 2;
    }
    const double P = pow_nonneg(g, k) + b;
    const double Q = std::pow(P, -1 / k), Q1 = -Q / (k * P), Q2 = (1 / k + 1) * Q / (k * P * P);
    const double Q_g = Q1 * P_g;
    return {Q + g * Q_g, g * Q1, 2 * Q_g + g * (Q2 * P_g * P_g + Q1 * P_gg), Q1 + g * Q2 * P_g,
            g * Q2};
  }
  // Eq. 18 as phi = sigma(mu) with mu = gamma / sigma(beta / eps) = gamma (1 + eps / beta);
  // sigma' = rho^2 and sigma'' = -2 rho^3 with rho = 1 / (1 + mu).
  const double e_b = nf.eps / b;
  const double mu = g * (1 + e_b);
  const double mu_g = 1 + e_b, mu_b = -g * e_b / b, mu_gb = -e_b / b, mu_bb = 2 * g * e_b / (b * b);
  const double rho = 1 / (1 + mu), s1 = rho * rho, s2 = -2 * rho * s1;
  return {s1 * mu_g, s1 * mu_b, s2 * mu_g * mu_g, s2 * mu_g * mu_b + s1 * mu_gb,
          s2 * mu_b * mu_b + s1 * mu_bb};
}

}  // namespace

NfEval phi_z(const SensorModel& m, const NfParams& nf, const Vec3& z) {
  NfEval r;
  // y = c(z) with grad_z y_i (the rows of Dc) and Hess_z y_i, feature by feature (eq. 15,
  // Section III; docs/model.md, "Sensor map"): dX/dz = (-cos alpha / h, -sin alpha / h, D),
  // dD/dz = (sin alpha / h, -cos alpha / h, -X). With y = X / (t D), t = tan(half_fov):
  // grad y = w / (t D) with w = dX - (X / D) dD, and
  // Hess y = (K / t - dD grad y^T - grad y dD^T) / D, where K = Hess X - (X / D) Hess D is
  // zero but for its alpha row and column, (-w2, w1, 0).
  const FeatureFrame<double> f = feature_frame(m, z[0], z[1], z[2]);
  const double ch = f.cos_alpha / m.h, sh = f.sin_alpha / m.h;
  std::array<double, 3> y;
  std::array<Vec3, 3> dy;
  std::array<Mat3, 3> Hy;
  for (int i = 0; i < 3; ++i) {
    const double X = f.X[i], D = f.D[i];
    if (!(D > 0)) return r;
    y[i] = X / (D * m.tan_half_fov);
    const Vec3 dD(sh, -ch, -X);
    const Vec3 w = Vec3(-ch, -sh, D) - (X / D) * dD;
    dy[i] = w / (m.tan_half_fov * D);
    Mat3 K = Mat3::Zero();
    K(0, 2) = K(2, 0) = -w[1];
    K(1, 2) = K(2, 1) = w[0];
    Hy[i] = (K / m.tan_half_fov - (dD * dy[i].transpose() + dy[i] * dD.transpose())) / D;
  }
  if (!in_image_simplex(Vec3(y[0], y[1], y[2]))) return r;

  // beta = A B C E, the four faces of I (docs/model.md, "Navigation functions"), and its
  // derivatives in y.
  const double A = 1 + y[0], B = y[1] - y[0], C = y[2] - y[1], E = 1 - y[2];
  const Vec3 b_y(C * E * (B - A), A * E * (C - B), A * B * (E - C));
  Mat3 b_yy;
  b_yy << -2 * C * E, E * (A - B + C), (B - A) * (E - C),  //
      E * (A - B + C), -2 * A * E, A * (B - C + E),        //
      (B - A) * (E - C), A * (B - C + E), -2 * A * B;
  // Chain rule to z: grad beta = Dc^T b_y, Hess beta = Dc^T b_yy Dc + sum_i b_y,i Hess y_i,
  // summed as symmetric terms.
  Vec3 b_z = Vec3::Zero();
  Mat3 b_zz = Mat3::Zero();
  for (int i = 0; i < 3; ++i) {
    b_z += b_y[i] * dy[i];
    b_zz += b_y[i] * Hy[i] + b_yy(i, i) * (dy[i] * dy[i].transpose());
    for (int j = i + 1; j < 3; ++j)
      b_zz += b_yy(i, j) * (dy[i] * dy[j].transpose() + dy[j] * dy[i].transpose());
  }

  // gamma (Section III-A): gradient (z - z0) weighted, Hessian diag(1, 1, w_alpha).
  const double g = gamma(nf, z[0], z[1], z[2]);
  const Vec3 g_z(z[0] - nf.z_goal[0], z[1] - nf.z_goal[1], nf.alpha_weight * (z[2] - nf.z_goal[2]));

  const double b = beta(y);
  const PhiPartials F = phi_partials(nf, g, b);
  r.phi = phi_of(nf, g, b);
  r.grad = F.g * g_z + F.b * b_z;
  r.hess = F.b * b_zz + F.gg * (g_z * g_z.transpose()) +
           F.gb * (g_z * b_z.transpose() + b_z * g_z.transpose()) + F.bb * (b_z * b_z.transpose());
  r.hess.diagonal() += F.g * Vec3(1, 1, nf.alpha_weight);
  r.beta = b;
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
