// Navigation functions: docs/model.md reference values, the analytic derivatives against finite
// differences and forward-mode differentiation, and phi = 1 outside V.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <vector>

#include "panservo/core/nav.hpp"
#include "util.hpp"

namespace panservo {
namespace {

using test::reference_nf;
using test::rel;
using test::unit_sensor;

struct NfRow {
  Vec3 z;
  double phi_new;
  Vec3 grad_new;
  double phi_kr, beta;
};
const NfRow kRows[] = {
    {{0.5, -3, 0.2},
     0.666181427121,
     {0.180232744417, -0.394392162417, 0.099638376751},
     0.94711699229,
     0.0477551668666},
    {{-0.7, -2.5, -0.3},
     0.54303734711,
     {-0.424474469064, -0.34524296693, -0.242886951734},
     0.873177848169,
     0.053661759122},
    {{0.1, -4, 0.05},
     0.885329753706,
     {0.0056790639, -0.12620591959, 0.005371317409},
     0.995667047905,
     0.0351086237133},
};

TEST(NavigationFunction, ReferenceValues) {
  const SensorModel m = unit_sensor();
  for (const NfRow& r : kRows) {
    const NfEval e = phi_z(m, reference_nf(NfKind::eq18), r.z);
    ASSERT_TRUE(e.inside);
    EXPECT_LT(rel(e.phi, r.phi_new), 1e-9);
    EXPECT_LT(rel(e.beta, r.beta), 1e-9);
    // The table gives 10 or more significant digits except for a few gradient entries.
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(e.grad[i], r.grad_new[i], 1e-9);
    EXPECT_LT(rel(phi_z(m, reference_nf(NfKind::kr), r.z).phi, r.phi_kr), 1e-9);
    EXPECT_LT(rel(phi_z_value(m, reference_nf(NfKind::kr), r.z), r.phi_kr), 1e-9);
    EXPECT_LT(rel(phi_z_value(m, reference_nf(NfKind::eq18), r.z), r.phi_new), 1e-9);
  }
}

TEST(NavigationFunction, ZeroAtGoalWithZeroGradient) {
  for (NfKind kind : {NfKind::eq18, NfKind::kr}) {
    const NfEval e = phi_z(unit_sensor(), reference_nf(kind), {0, -2, 0});
    EXPECT_TRUE(e.inside);
    EXPECT_EQ(e.phi, 0.0);
    EXPECT_EQ(e.grad.norm(), 0.0);
    EXPECT_TRUE(e.hess.allFinite());
    // The Hessian at the goal is positive definite (a non-degenerate minimum).
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat3>(e.hess).eigenvalues().minCoeff(), 0.0);
  }
}

TEST(NavigationFunction, TendsToOneAtTheBoundaryOfV) {
  // Panning towards the edge of the field of view (bisected to 1e-9 rad), phi rises to 1.
  const SensorModel m = unit_sensor();
  for (NfKind kind : {NfKind::eq18, NfKind::kr}) {
    double in = 0.0, out = 1.0;
    while (out - in > 1e-9) {
      const double mid = 0.5 * (in + out);
      (in_visible_set(m, {0.0, -2.0, mid}) ? in : out) = mid;
    }
    EXPECT_GT(phi_z_value(m, reference_nf(kind), {0.0, -2.0, in}), 1 - 1e-6);
    EXPECT_LT(phi_z_value(m, reference_nf(kind), {0.0, -2.0, in - 0.05}), 0.99);
  }
}

// phi_z's analytic gradient and Hessian (nav.cpp) against central differences, with a
// half-spacing and a field of view other than 1 so that every h and tan(half_fov) counts.
TEST(NavigationFunction, GradientAndHessianMatchFiniteDifferences) {
  std::mt19937_64 rng(2);
  for (const SensorModel& m :
       {SensorModel::from_degrees(1.0, 45.0), SensorModel::from_degrees(1.3, 30.0)}) {
    for (NfKind kind : {NfKind::eq18, NfKind::kr}) {
      NfParams nf = reference_nf(kind);
      nf.alpha_weight = 1.7;
      nf.k = kind == NfKind::kr ? 3.0 : 2.0;
      int checked = 0;
      for (int n = 0; n < 1000; ++n) {
        const Vec3 z = test::random_visible(rng, m);
        const NfEval e = phi_z(m, nf, z);
        ASSERT_TRUE(e.inside);
        const double h = 1e-5;
        bool near_edge = false;
        Vec3 g_fd;
        Mat3 H_fd;
        for (int k = 0; k < 3; ++k) {
          const Vec3 dz = Vec3::Unit(k) * h;
          if (!in_visible_set(m, z + dz) || !in_visible_set(m, z - dz)) near_edge = true;
          g_fd[k] = (phi_z_value(m, nf, z + dz) - phi_z_value(m, nf, z - dz)) / (2 * h);
          H_fd.col(k) = (phi_z(m, nf, z + dz).grad - phi_z(m, nf, z - dz).grad) / (2 * h);
        }
        if (near_edge) continue;
        ++checked;
        EXPECT_LT((e.grad - g_fd).norm(), 1e-6 * std::max(1.0, e.grad.norm())) << z.transpose();
        EXPECT_LT((e.hess - H_fd).norm(), 1e-5 * std::max(1.0, e.hess.norm())) << z.transpose();
        EXPECT_LT((e.hess - e.hess.transpose()).norm(), 1e-9 * std::max(1.0, e.hess.norm()));
      }
      EXPECT_GT(checked, 950);
    }
  }
}

// phi_z by second-order forward-mode differentiation (jet.hpp) through the same templates c,
// beta, gamma and eq. 17 or 18: the reference for the analytic derivatives in nav.cpp.
NfEval phi_z_forward_mode(const SensorModel& m, const NfParams& nf, const Vec3& z) {
  const Jet p1 = Jet::variable(z[0], 0), p2 = Jet::variable(z[1], 1), al = Jet::variable(z[2], 2);
  const Jet phi = phi_of(nf, gamma(nf, p1, p2, al), beta(sensor_map(m, p1, p2, al)));
  NfEval e;
  e.phi = phi.v;
  e.grad = phi.g;
  e.hess = phi.H;
  return e;
}

TEST(NavigationFunction, AnalyticDerivativesMatchForwardMode) {
  std::mt19937_64 rng(5);
  const SensorModel m = SensorModel::from_degrees(1.3, 30.0);
  struct Case {
    NfKind kind;
    double k;
  };
  for (const Case& c : {Case{NfKind::eq18, 2}, Case{NfKind::kr, 1}, Case{NfKind::kr, 2},
                        Case{NfKind::kr, 3}, Case{NfKind::kr, 2.5}}) {
    NfParams nf = reference_nf(c.kind);
    nf.k = c.k;
    nf.alpha_weight = 1.7;
    nf.eps = 0.07;
    nf.z_goal = {0.3, -2.6, 0.1};
    std::vector<Vec3> points = {nf.z_goal};  // the goal, where gamma = 0
    for (int n = 0; n < 2000; ++n) points.push_back(test::random_visible(rng, m));
    for (const Vec3& z : points) {
      const NfEval a = phi_z(m, nf, z), f = phi_z_forward_mode(m, nf, z);
      ASSERT_TRUE(a.inside);
      EXPECT_LT(std::abs(a.phi - f.phi), 1e-12) << z.transpose();
      EXPECT_LT((a.grad - f.grad).norm(), 1e-10 * std::max(1.0, f.grad.norm())) << z.transpose();
      EXPECT_LT((a.hess - f.hess).norm(), 1e-10 * std::max(1.0, f.hess.norm())) << z.transpose();
    }
  }
}

TEST(NavigationFunction, IsOneOutsideVWhereTheRawFormulaIsNot) {
  // The raw formula shows false low-phi lobes outside V; phi_z must not.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-4, 4), ua(-kPi, kPi);
  const SensorModel m = unit_sensor();
  const NfParams nf = reference_nf();
  int lobes = 0;
  for (int n = 0; n < 20000; ++n) {
    const Vec3 z(u(rng), u(rng), ua(rng));
    if (in_visible_set(m, z)) continue;
    const auto y = sensor_map(m, z[0], z[1], z[2]);
    const double b = beta(y);
    if (b > 0 && phi_of(nf, gamma(nf, z[0], z[1], z[2]), b) < 0.9) ++lobes;
    EXPECT_EQ(phi_z_value(m, nf, z), 1.0);
    const NfEval e = phi_z(m, nf, z);
    EXPECT_FALSE(e.inside);
    EXPECT_EQ(e.phi, 1.0);
    EXPECT_EQ(e.grad.norm(), 0.0);
  }
  EXPECT_GT(lobes, 0) << "the raw formula should have low values outside V";
}

TEST(NavigationFunction, Upsilon2IsTheMaximumOfPfSquared) {
  const SensorModel m = unit_sensor();
  const NfParams nf = reference_nf();
  const double ups = estimate_upsilon2(m, nf);
  EXPECT_GT(ups, 0.0);
  // No random point of V exceeds the estimate (by more than 1%).
  std::mt19937_64 rng(4);
  double seen = 0;
  for (int n = 0; n < 100000; ++n) {
    const Vec3 z = test::random_visible(rng, m, 8.0);
    seen = std::max(seen, phi_z(m, nf, z).grad.head<2>().squaredNorm());
  }
  EXPECT_LE(seen, ups * 1.01);
  EXPECT_GT(seen, ups * 0.2);  // and the estimate is not wildly above what V holds
}

// |Pf|^2 at y in I, or 0.
double pf2_at_y(const SensorModel& m, const NfParams& nf, const Vec3& y) {
  if (!in_image_simplex(y)) return 0;
  const NfEval e = phi_z(m, nf, c_inv(m, y));
  return e.inside ? e.grad.head<2>().squaredNorm() : 0.0;
}

// I through softmax coordinates: the four gaps (1 + y1, y2 - y1, y3 - y2, 1 - y3) are
// 2 exp(w_i) / sum exp(w), w = (w1, w2, w3, 0); every face and edge is some w_i -> -inf.
Vec3 y_of_softmax(const Vec3& w) {
  const Eigen::Vector4d e(std::exp(w[0]), std::exp(w[1]), std::exp(w[2]), 1.0);
  const Eigen::Vector4d g = 2 * e / e.sum();
  return {-1 + g[0], -1 + g[0] + g[1], 1 - g[3]};
}

// A brute-force reference for sup over V of |Pf|^2, independent of estimate_upsilon2's charts:
// the face limits (a gap of 1e-12) on a dense triangular grid of each face, a uniform grid of I,
// a dense grid of spheres around the goal at radii from 1e-8 to 4, then Nelder-Mead in softmax
// coordinates from the 12 best points.
double brute_force_upsilon2(const SensorModel& m, const NfParams& nf) {
  std::vector<std::pair<double, Vec3>> pts;  // (|Pf|^2, y)
  const auto add = [&](const Vec3& y) {
    const double v = pf2_at_y(m, nf, y);
    if (v > 0) pts.emplace_back(v, y);
  };
  constexpr int n2 = 160, n3 = 90;
  for (int f = 0; f < 4; ++f)
    for (int a = 1; a < n2; ++a)
      for (int b = 1; a + b < n2; ++b) {
        const double w[3] = {double(a), double(b), double(n2 - a - b)};
        Eigen::Vector4d g;
        for (int i = 0, o = 0; i < 4; ++i) g[i] = i == f ? 1e-12 : (2 - 1e-12) * w[o++] / n2;
        add(f == 3 ? Vec3(-1 + g[0], -1 + g[0] + g[1], 1 - g[3])
                   : Vec3(1 - g[3] - g[2] - g[1], 1 - g[3] - g[2], 1 - g[3]));
      }
  for (int i = 0; i < n3; ++i)
    for (int j = i + 1; j < n3; ++j)
      for (int k = j + 1; k < n3; ++k)
        add(Vec3(-1 + 2.0 * (i + 0.5) / n3, -1 + 2.0 * (j + 0.5) / n3, -1 + 2.0 * (k + 0.5) / n3));
  for (int r = 0; r < 60; ++r)
    for (int a = 0; a < 32; ++a)
      for (int b = 0; b < 15; ++b) {
        const double rad = 4 * std::pow(1e-8 / 4, r / 59.0), th = 2 * kPi * a / 32,
                     ps = -kPi / 2 + kPi * (b + 0.5) / 15;
        const Vec3 z =
            nf.z_goal + rad * Vec3(std::cos(ps) * std::cos(th), std::cos(ps) * std::sin(th),
                                   std::sin(ps) / std::sqrt(nf.alpha_weight));
        if (in_visible_set(m, z)) add(c(m, z));
      }
  std::partial_sort(pts.begin(), pts.begin() + std::min<std::size_t>(12, pts.size()), pts.end(),
                    [](const auto& x, const auto& y) { return x.first > y.first; });
  double best = pts.empty() ? 0 : pts.front().first;
  for (std::size_t s = 0; s < std::min<std::size_t>(12, pts.size()); ++s) {
    // Nelder-Mead (reflection, expansion, contraction, shrink) maximising in w.
    const Vec3 y0 = pts[s].second;
    const Eigen::Vector4d g0(1 + y0[0], y0[1] - y0[0], y0[2] - y0[1], 1 - y0[2]);
    const Vec3 w0 = (g0.head<3>() / g0[3]).array().log();
    std::array<Vec3, 4> x{w0, w0, w0, w0};
    std::array<double, 4> fx;
    for (int d = 0; d < 3; ++d) x[d + 1][d] += 0.5;
    const auto f = [&](const Vec3& w) { return pf2_at_y(m, nf, y_of_softmax(w)); };
    for (int i = 0; i < 4; ++i) fx[i] = f(x[i]);
    for (int it = 0; it < 3000; ++it) {
      std::array<int, 4> o{0, 1, 2, 3};
      std::sort(o.begin(), o.end(), [&](int p, int q) { return fx[p] > fx[q]; });
      const Vec3 cen = (x[o[0]] + x[o[1]] + x[o[2]]) / 3;
      const Vec3 xr = cen + (cen - x[o[3]]);
      const double fr = f(xr);
      if (fr > fx[o[0]]) {
        const Vec3 xe = cen + 2 * (cen - x[o[3]]);
        const double fe = f(xe);
        x[o[3]] = fe > fr ? xe : xr;
        fx[o[3]] = std::max(fe, fr);
      } else if (fr > fx[o[2]]) {
        x[o[3]] = xr, fx[o[3]] = fr;
      } else {
        const Vec3 xc = cen + 0.5 * (x[o[3]] - cen);
        const double fc = f(xc);
        if (fc > fx[o[3]]) {
          x[o[3]] = xc, fx[o[3]] = fc;
        } else {
          for (int i = 1; i < 4; ++i) x[o[i]] = x[o[0]] + 0.5 * (x[o[i]] - x[o[0]]);
          for (int i = 1; i < 4; ++i) fx[o[i]] = f(x[o[i]]);
        }
      }
    }
    best = std::max(best, *std::max_element(fx.begin(), fx.end()));
  }
  return best;
}

// The estimate against the brute-force reference, for goals on and off the camera axis
// (alpha* = 0.4 puts feature 3 near the edge of the image, where the old 40^3 log-gap grid
// found 0.81 for eq. 18 with eps = 0.5), both kinds, small and large eps, and another h and
// field of view.
TEST(NavigationFunction, Upsilon2MatchesABruteForceReference) {
  struct Case {
    SensorModel m;
    NfKind kind;
    double eps, k, w;
    Vec3 goal;
  };
  const SensorModel unit = unit_sensor(), other = SensorModel::from_degrees(1.3, 30.0);
  const Case cases[] = {
      {unit, NfKind::eq18, 0.1, 2, 1, {0, -2, 0}},
      {unit, NfKind::eq18, 0.5, 2, 1, {0.12, -3, 0.4}},
      {unit, NfKind::eq18, 0.01, 2, 1, {1.5, -2, 0.6}},
      {unit, NfKind::eq18, 100, 2, 1, {-0.8, -2.5, -0.45}},
      {unit, NfKind::eq18, 0.1, 2, 1, {0, -6, 0}},
      {unit, NfKind::eq18, 3, 2, 2.5, {-2, -3, -0.7}},
      {unit, NfKind::kr, 0.1, 1.04, 1, {0.12, -3, 0.4}},
      {unit, NfKind::kr, 0.1, 2, 1, {1.5, -2, 0.6}},
      {unit, NfKind::kr, 0.1, 2, 1, {0.3, -1.5, 0.3}},
      {other, NfKind::eq18, 0.2, 2, 1, {0.4, -4, 0.25}},
      {other, NfKind::kr, 0.1, 3, 0.5, {-0.5, -3.5, -0.2}},
  };
  for (const Case& c : cases) {
    NfParams nf = reference_nf(c.kind);
    nf.eps = c.eps;
    nf.k = c.k;
    nf.alpha_weight = c.w;
    nf.z_goal = c.goal;
    ASSERT_TRUE(in_visible_set(c.m, c.goal));
    const double est = estimate_upsilon2(c.m, nf), ref = brute_force_upsilon2(c.m, nf);
    EXPECT_GE(est, ref * (1 - 1e-6)) << "goal " << c.goal.transpose() << " eps " << c.eps;
    // Nothing in a uniform sample of V is above it.
    std::mt19937_64 rng(6);
    double seen = 0;
    for (int n = 0; n < 20000; ++n) {
      const Vec3 z = test::random_visible(rng, c.m, 8.0);
      seen = std::max(seen, phi_z(c.m, nf, z).grad.head<2>().squaredNorm());
    }
    EXPECT_LE(seen, est) << "goal " << c.goal.transpose();
  }
}

}  // namespace
}  // namespace panservo
