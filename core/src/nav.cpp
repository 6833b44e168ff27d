#include "panservo/core/nav.hpp"

#include <algorithm>
#include <cmath>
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
  return phi_z(m, nf, z, feature_frame(m, z[0], z[1], z[2]));
}

NfEval phi_z(const SensorModel& m, const NfParams& nf, const Vec3& z,
             const FeatureFrame<double>& f) {
  NfEval r;
  // y = c(z) with grad_z y_i (the rows of Dc) and Hess_z y_i, feature by feature (eq. 15,
  // Section III; docs/model.md, "Sensor map"): dX/dz = (-cos alpha / h, -sin alpha / h, D),
  // dD/dz = (sin alpha / h, -cos alpha / h, -X). With y = X / (t D), t = tan(half_fov):
  // grad y = w / (t D) with w = dX - (X / D) dD, and
  // Hess y = (K / t - dD grad y^T - grad y dD^T) / D, where K = Hess X - (X / D) Hess D is
  // zero but for its alpha row and column, (-w2, w1, 0).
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

namespace {

// |Pf|^2 = |(f1, f2)|^2 at z (Proposition 1), or -1 outside V.
double pf2(const SensorModel& m, const NfParams& nf, const Vec3& z) {
  const NfEval e = phi_z(m, nf, z);
  return e.inside ? e.grad.head<2>().squaredNorm() : -1.0;
}

// The search charts of estimate_upsilon2 (docs/controller.md, "Upsilon2"). I is the simplex of
// the four gaps G = (1 + y1, y2 - y1, y3 - y2, 1 - y3), which sum to 2. Face chart j (0..3)
// covers the points whose gap j is the largest: u in [0, 1]^3 gives the other three gaps as
// exp(kLogGap u^2), from 1 down to 1e-15 (about the resolution of y in double precision), and
// G_j = 2 - their sum. Every face, edge and corner of I is some gaps going to 0, which the
// chart resolves on a logarithmic scale, and u^2 keeps the large gaps finely spaced too.
// Chart 4 is the neighbourhood of the goal: u = (s, theta, psi) gives
// z = z0 + r (cos psi cos theta, cos psi sin theta, sin psi / sqrt(w_alpha)) with
// r = 4 h 1e-10^s, so that gamma = r^2 / 2.
constexpr double kLogGap = -34.538776394910684;  // log(1e-15)
constexpr int kGoalChart = 4;

// y from the gaps, summed from the end of I nearest the small gaps so that they keep their
// digits.
Vec3 y_of_gaps(int j, const std::array<double, 4>& G) {
  switch (j) {
    case 0:
      return {1 - G[3] - G[2] - G[1], 1 - G[3] - G[2], 1 - G[3]};
    case 1:
      return {-1 + G[0], 1 - G[3] - G[2], 1 - G[3]};
    case 2:
      return {-1 + G[0], -1 + G[0] + G[1], 1 - G[3]};
    default:
      return {-1 + G[0], -1 + G[0] + G[1], -1 + G[0] + G[1] + G[2]};
  }
}

bool chart_point(const SensorModel& m, const NfParams& nf, int j, const Vec3& u, Vec3* z) {
  if (j == kGoalChart) {
    const double r = 4 * m.h * std::pow(1e-10, std::clamp(u[0], 0.0, 1.0));
    const double psi = std::clamp(u[2], -kPi / 2, kPi / 2);
    *z = nf.z_goal + r * Vec3(std::cos(psi) * std::cos(u[1]), std::cos(psi) * std::sin(u[1]),
                              std::sin(psi) / std::sqrt(nf.alpha_weight));
    return true;
  }
  std::array<double, 4> G;
  double others = 0;
  for (int i = 0, o = 0; i < 4; ++i) {
    if (i == j) continue;
    const double v = std::clamp(u[o++], 0.0, 1.0);
    G[i] = std::exp(kLogGap * v * v);
    others += G[i];
  }
  G[j] = 2 - others;
  if (!(G[j] > 0)) return false;
  *z = c_inv(m, y_of_gaps(j, G));
  return true;
}

struct Candidate {
  double v;  // |Pf|^2
  int chart;
  Vec3 u;
};

// The face chart's coordinates of a point y of I.
Candidate face_candidate(const Vec3& y, double v) {
  const std::array<double, 4> G{1 + y[0], y[1] - y[0], y[2] - y[1], 1 - y[2]};
  const int j = static_cast<int>(std::max_element(G.begin(), G.end()) - G.begin());
  Candidate c{v, j, Vec3::Zero()};
  for (int i = 0, o = 0; i < 4; ++i)
    if (i != j)
      c.u[o++] = std::sqrt(std::clamp(std::log(std::max(G[i], 1e-300)) / kLogGap, 0.0, 1.0));
  return c;
}

}  // namespace

double estimate_upsilon2(const SensorModel& m, const NfParams& nf) {
  // The supremum of |Pf|^2 over V sits in one of three kinds of place, each seeded on its own:
  // in the layer along a face of I (where phi climbs to 1 and |grad phi| tends to
  // |grad beta| / (eps gamma), eq. 18, or |grad beta| / (k gamma^k), eq. 17), sharpest where
  // the face comes nearest the goal; near the goal itself when eps is large (phi = sigma(K gamma)
  // with K = 1 + eps / beta peaks at gamma = 2 / (3 K)); or anywhere in between. Seeds: a grid
  // on each face chart and on the goal chart, and the points where rays from the goal leave V.
  // The best seeds are then refined by compass search in their chart.
  constexpr int n_face = 8, n_r = 12, n_theta = 8, n_psi = 5, ray_theta = 16, ray_psi = 7;
  constexpr std::size_t keep = 8;
  constexpr int max_evals_per_start = 600;
  std::vector<Candidate> seeds;
  const auto eval = [&](int j, const Vec3& u) {
    Vec3 z;
    return chart_point(m, nf, j, u, &z) ? pf2(m, nf, z) : -1.0;
  };
  const auto add = [&](int j, const Vec3& u) {
    const double v = eval(j, u);
    if (v > 0) seeds.push_back({v, j, u});
  };
  const double du = 1.0 / (n_face - 1);
  for (int j = 0; j < 4; ++j)
    for (int a = 0; a < n_face; ++a)
      for (int b = 0; b < n_face; ++b)
        for (int d = 0; d < n_face; ++d) {
          const Vec3 u(a * du, b * du, d * du);
          const Vec3 g = (kLogGap * u.array().square()).exp();
          if (2 - g.sum() >= g.maxCoeff()) add(j, u);  // gap j is the largest
        }
  for (int a = 0; a < n_r; ++a)
    for (int b = 0; b < n_theta; ++b)
      for (int d = 0; d < n_psi; ++d)
        add(kGoalChart, Vec3(static_cast<double>(a) / (n_r - 1), 2 * kPi * b / n_theta,
                             -kPi / 2 + kPi * (d + 0.5) / n_psi));
  // Rays from the goal, in the metric of gamma, to where they first leave V (bisected to
  // rounding): points in the layer of the faces nearest the goal.
  for (int b = 0; b < ray_theta; ++b)
    for (int d = 0; d < ray_psi; ++d) {
      const double theta = 2 * kPi * (b + 0.5 * (d % 2)) / ray_theta;
      const double psi = -kPi / 2 + kPi * (d + 0.5) / ray_psi;
      const Vec3 dir(std::cos(psi) * std::cos(theta), std::cos(psi) * std::sin(theta),
                     std::sin(psi) / std::sqrt(nf.alpha_weight));
      double in = 0, out = 1e-3 * m.h;
      while (in_visible_set(m, nf.z_goal + out * dir) && out < 1e3 * m.h) in = out, out *= 2;
      if (in == 0 || out >= 1e3 * m.h) continue;
      for (int i = 0; i < 60 && out - in > 1e-15 * out; ++i) {
        const double mid = 0.5 * (in + out);
        (in_visible_set(m, nf.z_goal + mid * dir) ? in : out) = mid;
      }
      const Vec3 z = nf.z_goal + in * dir;
      const double v = pf2(m, nf, z);
      if (v > 0) seeds.push_back(face_candidate(c(m, z), v));
    }

  const std::size_t n_keep = std::min(keep, seeds.size());
  std::partial_sort(seeds.begin(), seeds.begin() + n_keep, seeds.end(),
                    [](const Candidate& a, const Candidate& b) { return a.v > b.v; });
  double top = 0;
  for (std::size_t s = 0; s < n_keep; ++s) {
    Candidate x = seeds[s];
    Vec3 h = x.chart == kGoalChart ? Vec3(1.0 / (n_r - 1), 2 * kPi / n_theta, kPi / n_psi)
                                   : Vec3::Constant(du);
    for (int evals = 0; h.maxCoeff() > 1e-7 && evals < max_evals_per_start;) {
      bool moved = false;
      for (int d = 0; d < 3; ++d)
        for (double sign : {-1.0, 1.0}) {
          Vec3 t = x.u;
          t[d] += sign * h[d];
          const double v = eval(x.chart, t);
          ++evals;
          if (v > x.v) {
            x.v = v;
            x.u = t;
            moved = true;
          }
        }
      if (!moved) h *= 0.5;
    }
    top = std::max(top, x.v);
  }
  return top;
}

}  // namespace panservo
