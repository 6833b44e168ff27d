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

}  // namespace
}  // namespace panservo
