// certify --prove: etadot bounded over boxes with Boost.Interval, branch and bound on the band
// (docs/certify.md, "Proof"). The navigation function's gradient and Hessian come from the
// core's templates (feature_frame, sensor_map, beta, gamma, phi_of) instantiated on a
// second-order jet whose scalar is an interval; the same code with a double scalar gives the
// point values the split heuristic uses.
#include "panservo/app/prove.hpp"

#include <algorithm>
#include <boost/numeric/interval.hpp>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>
#include <string>

#include "panservo/app/sweep.hpp"
#include "panservo/core/nav.hpp"

namespace panservo {

namespace {

namespace bi = boost::numeric::interval_lib;

// libm's transcendental functions are not correctly rounded: each result is moved outward by
// kUlps units in the last place (glibc documents at most 1-2 ulp for sin, cos, exp, log on
// x86-64), then clamped to the function's range where it has one.
constexpr int kUlps = 4;

double down(double v) {
  for (int i = 0; i < kUlps; ++i) v = std::nextafter(v, -std::numeric_limits<double>::infinity());
  return v;
}
double up(double v) {
  for (int i = 0; i < kUlps; ++i) v = std::nextafter(v, std::numeric_limits<double>::infinity());
  return v;
}

// Boost.Interval's arithmetic with hardware rounding: each operation in the directed mode, and
// the mode back to nearest after it, so that the double arithmetic between interval operations
// (the model's constants the core's templates compute, 1 / h and 1 / eps) rounds as the
// controller's own does. Transcendental functions are evaluated in round-to-nearest, then
// widened.
struct Rounding : bi::rounded_arith_std<double> {
  // f evaluated in the directed mode (dir < 0: down, else up), then the mode back to nearest.
  template <class F>
  double directed(int dir, const F& f) {
    if (dir < 0)
      this->downward();
    else
      this->upward();
    const double r = this->force_rounding(f());
    this->to_nearest();
    return r;
  }
  double add_down(double x, double y) {
    return directed(-1, [&] { return x + y; });
  }
  double add_up(double x, double y) {
    return directed(1, [&] { return x + y; });
  }
  double sub_down(double x, double y) {
    return directed(-1, [&] { return x - y; });
  }
  double sub_up(double x, double y) {
    return directed(1, [&] { return x - y; });
  }
  double mul_down(double x, double y) {
    return directed(-1, [&] { return x * y; });
  }
  double mul_up(double x, double y) {
    return directed(1, [&] { return x * y; });
  }
  double div_down(double x, double y) {
    return directed(-1, [&] { return x / y; });
  }
  double div_up(double x, double y) {
    return directed(1, [&] { return x / y; });
  }
  double sqrt_down(double x) {
    return directed(-1, [&] { return std::sqrt(x); });
  }
  double sqrt_up(double x) {
    return directed(1, [&] { return std::sqrt(x); });
  }
  double int_down(double x) {
    return directed(-1, [&] { return this->to_int(x); });
  }
  double int_up(double x) {
    return directed(1, [&] { return this->to_int(x); });
  }
  template <class U>
  double conv_down(const U& v) {
    return directed(-1, [&] { return static_cast<double>(v); });
  }
  template <class U>
  double conv_up(const U& v) {
    return directed(1, [&] { return static_cast<double>(v); });
  }
  double cos_down(double x) { return std::max(-1.0, down(std::cos(x))); }
  double cos_up(double x) { return std::min(1.0, up(std::cos(x))); }
  double sin_down(double x) { return std::max(-1.0, down(std::sin(x))); }
  double sin_up(double x) { return std::min(1.0, up(std::sin(x))); }
  double exp_down(double x) { return std::max(0.0, down(std::exp(x))); }
  double exp_up(double x) { return up(std::exp(x)); }
  double log_down(double x) { return down(std::log(x)); }
  double log_up(double x) { return up(std::log(x)); }
};

// The caller's rounding mode is kept and restored around each evaluation (save_state); inside,
// the mode is nearest between operations.
struct NearestState : bi::save_state<Rounding> {
  NearestState() { this->to_nearest(); }
};

using I = boost::numeric::interval<
    double, bi::policies<bi::save_state_nothing<Rounding>, bi::checking_base<double>>>;

// ---- scalar helpers, for double and for I ----

I sq(const I& x) {
  return boost::numeric::square(x);
}
double lower_of(const I& x) {
  return x.lower();
}

// The angles of the points of the box X x Y on the branch (-pi, pi]: the hull of the corners'
// angles when the box misses the origin and the negative x-axis (the angle is then monotone
// along each edge, and a convex set's angles are an arc between two corners), else [-pi, pi].
I angle(const I& y, const I& x) {
  const double pi_up = bi::constants::pi_upper<double>();
  // The origin, or a point of the negative x-axis (the branch cut), in the box.
  if (x.lower() <= 0 && y.lower() <= 0 && y.upper() >= 0) return I(-pi_up, pi_up);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double a : {x.lower(), x.upper()})
    for (double b : {y.lower(), y.upper()}) {
      const double t = std::atan2(b, a);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
  return I(std::max(-pi_up, down(lo)), std::min(pi_up, up(hi)));
}

bool usable(const I& x) {
  return !boost::numeric::empty(x) && std::isfinite(x.lower()) && std::isfinite(x.upper());
}

// ---- a second-order jet in (p1, p2, alpha) over a scalar S ----

template <class S>
struct J {
  S v{0.0};
  std::array<S, 3> g{S(0.0), S(0.0), S(0.0)};
  std::array<S, 6> H{S(0.0), S(0.0), S(0.0), S(0.0), S(0.0), S(0.0)};  // 00 01 02 11 12 22

  J() = default;
  J(const S& c) : v(c) {}  // NOLINT: values promote implicitly
  static J variable(const S& x, int i) {
    J j(x);
    j.g[static_cast<std::size_t>(i)] = S(1.0);
    return j;
  }
};

constexpr int kPair[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};

template <class S>
J<S> chain(const J<S>& a, const S& f, const S& df, const S& d2f) {
  J<S> r(f);
  for (int i = 0; i < 3; ++i) r.g[i] = df * a.g[i];
  for (int k = 0; k < 6; ++k) r.H[k] = df * a.H[k] + d2f * (a.g[kPair[k][0]] * a.g[kPair[k][1]]);
  return r;
}
template <class S>
J<S> operator+(const J<S>& a, const J<S>& b) {
  J<S> r(a.v + b.v);
  for (int i = 0; i < 3; ++i) r.g[i] = a.g[i] + b.g[i];
  for (int k = 0; k < 6; ++k) r.H[k] = a.H[k] + b.H[k];
  return r;
}
template <class S>
J<S> operator-(const J<S>& a) {
  J<S> r(-a.v);
  for (int i = 0; i < 3; ++i) r.g[i] = -a.g[i];
  for (int k = 0; k < 6; ++k) r.H[k] = -a.H[k];
  return r;
}
template <class S>
J<S> operator-(const J<S>& a, const J<S>& b) {
  J<S> r(a.v - b.v);
  for (int i = 0; i < 3; ++i) r.g[i] = a.g[i] - b.g[i];
  for (int k = 0; k < 6; ++k) r.H[k] = a.H[k] - b.H[k];
  return r;
}
template <class S>
J<S> operator*(const J<S>& a, double b) {
  J<S> r(a.v * b);
  for (int i = 0; i < 3; ++i) r.g[i] = a.g[i] * b;
  for (int k = 0; k < 6; ++k) r.H[k] = a.H[k] * b;
  return r;
}
template <class S>
J<S> operator*(double a, const J<S>& b) {
  return b * a;
}
template <class S>
J<S> operator+(const J<S>& a, double b) {
  J<S> r = a;
  r.v = a.v + b;
  return r;
}
template <class S>
J<S> operator+(double a, const J<S>& b) {
  return b + a;
}
template <class S>
J<S> operator-(const J<S>& a, double b) {
  return a + (-b);
}
template <class S>
J<S> operator-(double a, const J<S>& b) {
  return -b + a;
}
template <class S>
J<S> operator*(const J<S>& a, const J<S>& b) {
  J<S> r(a.v * b.v);
  for (int i = 0; i < 3; ++i) r.g[i] = a.v * b.g[i] + b.v * a.g[i];
  for (int k = 0; k < 6; ++k) {
    const int i = kPair[k][0], j = kPair[k][1];
    r.H[k] = a.v * b.H[k] + b.v * a.H[k] + (a.g[i] * b.g[j] + a.g[j] * b.g[i]);
  }
  return r;
}
template <class S>
J<S> inverse(const J<S>& b) {
  const S r = S(1.0) / b.v;
  return chain(b, r, -sq(r), 2.0 * r * sq(r));
}
template <class S>
J<S> operator/(const J<S>& a, const J<S>& b) {
  return a * inverse(b);
}
template <class S>
J<S> operator/(const J<S>& a, double b) {
  return a * (1.0 / b);
}
template <class S>
J<S> operator/(double a, const J<S>& b) {
  return a * inverse(b);
}
template <class S>
J<S> sin(const J<S>& a) {
  using std::cos;
  using std::sin;
  const S s = sin(a.v);
  return chain(a, s, S(cos(a.v)), S(-s));
}
template <class S>
J<S> cos(const J<S>& a) {
  using std::cos;
  using std::sin;
  const S c = cos(a.v);
  return chain(a, c, S(-sin(a.v)), S(-c));
}
// sigma(x) = x / (1 + x) = 1 - 1 / (1 + x), eq. 18: sigma' = r^2, sigma'' = -2 r^3.
template <class S>
J<S> sigma(const J<S>& x) {
  const S r = S(1.0) / (x.v + 1.0);
  return chain(x, S(1.0 - r), sq(r), -2.0 * r * sq(r));
}
// x^e for x > 0 (eq. 17): exp(e log x).
I power(const I& x, double e) {
  if (!(x.lower() > 0)) return I::whole();  // undecided: the box is split
  return boost::numeric::exp(e * boost::numeric::log(x));
}
template <class S>
J<S> pow(const J<S>& a, double e) {
  return chain(a, power(a.v, e), S(e * power(a.v, e - 1)), S(e * (e - 1) * power(a.v, e - 2)));
}
template <class S>
J<S> pow_nonneg(const J<S>& a, double e) {
  return pow(a, e);
}

// ---- etadot at a point or over a box ----

template <class S>
struct Eval {
  int visible = 0;  // 1: every state in V, -1: none, 0: not known
  S phi{0.0};
  // eta = base + (e_par^2 + e3^2) / 2; etadot = C0 + C1 e_par + C2 e3 + e^T H e with
  // -H >= lambda I (docs/certify.md, "Proof").
  S base{0.0}, C0{0.0}, C1{0.0}, C2{0.0}, lambda{0.0};
  // visible == 0: a lower bound of eta over the box's states in V (-inf when none is known).
  double eta_floor = -std::numeric_limits<double>::infinity();
};

// Proposition 1's eta and etadot (smooth orientation, feedforward graph error) at q, in the
// prover's coordinates. With theta_r, e_par and e3 as coordinates (docs/certify.md):
//   eta = Upsilon2 (1 - cos theta_r) + phi + (e_par^2 + (b^T f)^2 + e3^2) / 2,
//   etadot = -Upsilon2 k0 sin^2 theta_r - (B1^T f)^2 - f3^2 - k1 (e_par^2 + e3^2)
//            - (b^T f) (u1 u2 - b^T fdot),
// Appendix II's first line with eq. 9's command and the ideal plant substituted.
template <class S>
Eval<S> evaluate(const Controller& c, const std::array<S, 6>& q) {
  using std::cos;
  using std::sin;
  Eval<S> out;
  const SensorModel& m = c.sensor();
  const NfParams& nf = c.nf();
  const Gains& k = c.config().gains;
  const J<S> p1 = J<S>::variable(q[0], 0), p2 = J<S>::variable(q[1], 1),
             al = J<S>::variable(q[2], 2);
  // V: every depth positive and y in the open simplex I.
  const FeatureFrame<J<S>> fr = feature_frame(m, p1, p2, al);
  for (int i = 0; i < 3; ++i)
    if (lower_of(-fr.D[i].v) >= 0) {
      out.visible = -1;  // a feature at or behind the camera at every state of the box
      return out;
    }
  for (int i = 0; i < 3; ++i)
    if (!(lower_of(fr.D[i].v) > 0)) return out;  // not known
  std::array<J<S>, 3> y;
  for (int i = 0; i < 3; ++i) y[i] = fr.X[i] / (fr.D[i] * m.tan_half_fov);
  const S faces[4] = {1.0 + y[0].v, y[1].v - y[0].v, y[2].v - y[1].v, 1.0 - y[2].v};
  for (const S& f : faces)
    if (lower_of(-f) >= 0) {
      out.visible = -1;
      return out;
    }
  bool inside = true;
  for (const S& f : faces) inside = inside && lower_of(f) > 0;
  if (!inside) {
    // The box crosses a face of I. Its states in V have every face in (0, sup], so
    // beta <= the product of the sups, and phi (increasing in gamma, decreasing in beta, eqs. 17
    // and 18) is at least phi(inf gamma, sup beta): a floor of eta that can put the box above
    // the band.
    S b_hi(1.0);
    for (const S& f : faces) b_hi = b_hi * (S(0.0) - lower_of(-f));      // sup f
    const S g_lo(std::max(0.0, lower_of(gamma(nf, q[0], q[1], q[2]))));  // gamma >= 0
    const S phi_lo = phi_of(nf, J<S>(g_lo), J<S>(b_hi)).v;
    out.eta_floor =
        lower_of(S(c.upsilon2()) * (1.0 - cos(q[3])) + phi_lo + 0.5 * (sq(q[4]) + sq(q[5])));
    return out;
  }
  out.visible = 1;

  const J<S> phi = phi_of(nf, gamma(nf, p1, p2, al), beta(y));
  // f = -grad phi_z, Df = -Hess phi_z.
  const S f1 = -phi.g[0], f2 = -phi.g[1], f3 = -phi.g[2];
  const auto Df = [&](int i, int j) {
    const int a = std::min(i, j), b = std::max(i, j);
    return -phi.H[a == 0 ? b : (a == 1 ? 2 + b : 5)];
  };
  // Eq. 5 on Pf: phi_dir = r2 / (r2 + e2) angle(Pf).
  const S r2 = sq(f1) + sq(f2);
  const S e2 = sq(S(k.eps_angle));
  const S qd = r2 + e2;
  const S ang = angle(f2, f1);
  const S phi_dir = (1.0 - e2 / qd) * ang;
  const S th = phi_dir + q[3];
  const S ct = cos(th), st = sin(th);
  const S fB = f1 * ct + f2 * st, fb = f2 * ct - f1 * st;
  // zdot = (e_par + fB) B1 + (e3 + f3) E3 is affine in (e_par, e3), so are fdot = Df zdot, eq.
  // 7's u2 and b^T fdot, and etadot is a quadratic in (e_par, e3) whose coefficients depend on
  // (z, theta_r) alone: evaluated as such, e_par and e3 each enter once per monomial.
  S DB[3], DE[3];  // Df B1 and Df E3
  for (int i = 0; i < 3; ++i) {
    DB[i] = Df(i, 0) * ct + Df(i, 1) * st;
    DE[i] = Df(i, 2);
  }
  // phidot = d(phi_dir)/dPf . (fdot1, fdot2) (controller.cpp).
  const S w = S(2.0) * e2 * ang / sq(qd);
  const S g1 = w * f1 - f2 / qd, g2 = w * f2 + f1 / qd;
  const S gB = g1 * DB[0] + g2 * DB[1], gE = g1 * DE[0] + g2 * DE[1];
  const S bB = DB[1] * ct - DB[0] * st, bE = DE[1] * ct - DE[0] * st;
  const S s = sin(q[3]);
  // u2 = P0 + gB e_par + gE e3 (eq. 7), b^T fdot = Q0 + bB e_par + bE e3.
  const S P0 = fB * gB + f3 * gE - S(k.k0) * s;
  const S Q0 = fB * bB + f3 * bE;
  // etadot = C0 + C1 e_par + C2 e3 + C11 e_par^2 + C12 e_par e3 + C22 e3^2, from
  // -(b^T f) (u1 u2 - b^T fdot) with u1 = e_par + fB.
  const S U(c.upsilon2());
  const S C0 = -(U * S(k.k0)) * sq(s) - sq(fB) - sq(f3) - fb * (fB * P0 - Q0);
  const S C1 = -fb * (P0 + fB * gB - bB);
  const S C2 = -fb * (fB * gE - bE);
  const S C11 = -S(k.k1) - fb * gB;
  const S C12 = -fb * gE;
  out.phi = phi.v;
  out.base = U * (1.0 - cos(q[3])) + phi.v + 0.5 * sq(fb);
  out.C0 = C0;
  out.C1 = C1;
  out.C2 = C2;
  // H = [[C11, C12 / 2], [C12 / 2, -k1]]: by Gershgorin, -H >= lambda I with
  // lambda = k1 + min(0, -fb gB... ) - |C12| / 2, C11 = -k1 - fb gB.
  const S fbgB = fb * gB;
  out.lambda = S(k.k1) + S(std::min(0.0, lower_of(fbgB))) - 0.5 * abs(C12);
  (void)C11;
  return out;
}

std::array<I, 6> intervals(const ProveBox& b) {
  std::array<I, 6> q;
  for (std::size_t i = 0; i < 6; ++i) q[i] = I(b.lo[i], b.hi[i]);
  return q;
}

}  // namespace

bool ProveBox::contains(const ProveQ& q) const {
  for (std::size_t i = 0; i < 6; ++i)
    if (!(q[i] >= lo[i] && q[i] <= hi[i])) return false;
  return true;
}

void check_prove_spec(const Certify& cert, const ProveSpec& spec) {
  const auto band = format_number(spec.band_lo) + ":" + format_number(spec.band_hi);
  if (!(spec.band_lo >= 0 && spec.band_hi <= 1 && spec.band_lo < spec.band_hi))
    throw SceneError("--band " + band + ": needs 0 <= LO < HI <= 1");
  if (!(spec.budget > 0 && spec.budget <= 1e6))
    throw SceneError("--budget " + format_number(spec.budget) +
                     ": must be a number of seconds in (0, 1e6]");
  const ControllerConfig& cc = cert.controller().config();
  if (cc.orientation != Orientation::smooth || cc.graph_error != GraphError::feedforward)
    throw SceneError(
        "--prove: Proposition 1 is about the smooth orientation law with the feedforward graph "
        "error (controller.orientation = \"smooth\", controller.graph_error = \"feedforward\")");
}

namespace {

// The least and largest |(e_par, e3)| over the box's (e_par, e3) rectangle.
void radius_range(const ProveBox& b, double& lo, double& hi) {
  const auto gap = [](double l, double h) { return l > 0 ? l : (h < 0 ? -h : 0.0); };
  const auto far = [](double l, double h) { return std::max(std::abs(l), std::abs(h)); };
  const I g = sq(I(gap(b.lo[4], b.hi[4]))) + sq(I(gap(b.lo[5], b.hi[5])));
  const I f = sq(I(far(b.lo[4], b.hi[4]))) + sq(I(far(b.lo[5], b.hi[5])));
  lo = boost::numeric::sqrt(g).lower();
  hi = boost::numeric::sqrt(f).upper();
}

// An upper bound of max over r in [r0, r1] of C0 + A r - lambda r^2 (A >= 0).
double quadratic_bound(double C0, double A, double lambda, double r0, double r1) {
  const auto at = [&](double r) { return (I(C0) + I(A) * r - I(lambda) * sq(I(r))).upper(); };
  if (!(lambda > 0)) return at(r1);       // increasing in r
  const I rs = I(A) / (2.0 * I(lambda));  // the unconstrained maximiser
  if (rs.lower() > r1) return at(r1);
  if (rs.upper() < r0) return at(r0);
  return (I(C0) + sq(I(A)) / (4.0 * I(lambda))).upper();
}

// The largest D >= 0 (to a relative 1e-9, rounded down) with bound(D) < 0; bound(0) < 0.
template <class F>
double largest_margin(const F& bound) {
  double lo = 0, hi = 1;
  while (bound(hi) < 0 && hi < 1e12) {
    lo = hi;
    hi *= 2;
  }
  if (hi >= 1e12) return lo;
  for (int i = 0; i < 60 && hi - lo > 1e-9 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (bound(mid) < 0 ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

BoxEnclosure enclose(const Certify& cert, const ProveSpec& spec, const ProveBox& box) {
  BoxEnclosure r;
  const NearestState mode;
  const Eval<I> e = evaluate(cert.controller(), intervals(box));
  if (e.visible < 0) {
    r.kind = BoxEnclosure::Kind::outside;
    return r;
  }
  if (e.visible == 0 && e.eta_floor >= spec.band_hi) {
    r.kind = BoxEnclosure::Kind::outside;  // its states in V are above the band
    return r;
  }
  if (e.visible == 0) return r;
  for (const I* x : {&e.base, &e.C0, &e.C1, &e.C2, &e.lambda})
    if (!usable(*x)) return r;
  // The band is open, c_low < eta < c_high, with eta = base + |(e_par, e3)|^2 / 2: its states
  // in the box have |(e_par, e3)| in [r0, r1].
  double b0 = 0, b1 = 0;
  radius_range(box, b0, b1);
  const double R2 = (2.0 * (I(spec.band_hi) - e.base.lower())).upper();
  const double rho2 = (2.0 * (I(spec.band_lo) - e.base.upper())).lower();
  r.eta_lo = (e.base + 0.5 * sq(I(b0))).lower();
  r.eta_hi = (e.base + 0.5 * sq(I(b1))).upper();
  const double r1 = std::min(b1, R2 > 0 ? boost::numeric::sqrt(I(R2)).upper() : 0.0);
  const double r0 = std::max(b0, rho2 > 0 ? boost::numeric::sqrt(I(rho2)).lower() : 0.0);
  if (!(R2 > 0) || r0 > r1) {
    r.kind = BoxEnclosure::Kind::outside;
    return r;
  }
  // etadot <= C0 + |(C1, C2)| |e| - lambda |e|^2; a disturbance d fore-aft adds d e_par (C1 + d),
  // (d, w) adds (d, w) . (e_par, e3).
  const double a1 = boost::numeric::norm(e.C1), a2 = boost::numeric::norm(e.C2);
  const double C0 = e.C0.upper(), lam = e.lambda.lower();
  const auto fore = [&](double D) {
    return quadratic_bound(C0, boost::numeric::sqrt(sq(I(a1) + D) + sq(I(a2))).upper(), lam, r0,
                           r1);
  };
  const auto both = [&](double D) {
    return quadratic_bound(C0, (boost::numeric::sqrt(sq(I(a1)) + sq(I(a2))) + D).upper(), lam, r0,
                           r1);
  };
  r.etadot_lo = -std::numeric_limits<double>::infinity();
  r.etadot_hi = fore(0);
  r.fore_hi = std::min(r1, std::max(std::abs(box.lo[4]), std::abs(box.hi[4])));
  r.both_hi = r1;
  if (r.etadot_hi < 0) {
    r.kind = BoxEnclosure::Kind::negative;
    r.ratio_fore = largest_margin(fore);
    r.ratio_both = largest_margin(both);
  }
  return r;
}

bool state_of(const Controller& c, const ProveQ& q, BodyState& x) {
  const Vec3 z(q[0], q[1], q[2]);
  const ControllerOutput o = c.evaluate_task(z, Vec3::Zero(), 0);
  if (o.status != Status::ok) return false;
  const double theta = o.phi_dir + q[3];
  const double ct = std::cos(theta), st = std::sin(theta);
  x = {q[0], q[1], theta, q[2], q[4] + o.f[0] * ct + o.f[1] * st, q[5] + o.f[2]};
  return true;
}

ProveQ q_of(const Controller& c, const BodyState& x) {
  const ControllerOutput o = c.evaluate_task(x.z(), Vec3::Zero(), 0);
  const double ct = std::cos(x.theta), st = std::sin(x.theta);
  return {x.p1,
          x.p2,
          x.alpha,
          wrap_angle(x.theta - o.phi_dir),
          x.u1 - (o.f[0] * ct + o.f[1] * st),
          x.alphadot - o.f[2]};
}

ProveResult prove(const Certify& cert, const ProveSpec& spec) {
  check_prove_spec(cert, spec);
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  ProveResult res;
  const Controller& c = cert.controller();
  const NfParams& nf = c.nf();
  const double U = c.upsilon2();
  const double hi = spec.band_hi;
  // The first box holds every state of the band: eta >= Upsilon2 (1 - cos theta_r), so
  // |theta_r| <= acos(1 - c_high / Upsilon2); eta >= e_par^2 / 2 and e3^2 / 2, so both are
  // below sqrt(2 c_high); and for eq. 18, phi = sigma(gamma (1 + eps / beta)) >= sigma(gamma),
  // so gamma < c_high / (1 - c_high). Each is widened by a relative 1e-9.
  const double widen = 1 + 1e-9;
  const double t_max = hi / U >= 2 ? kPi : std::min(kPi, widen * std::acos(1 - hi / U) + 1e-300);
  const double e_max = widen * std::sqrt(2 * hi);
  const CertifyBox& cb = cert.box();
  ProveBox d;
  d.lo = {cb.p1_lo, cb.p2_lo, cb.alpha_lo, -t_max, -e_max, -e_max};
  d.hi = {cb.p1_hi, cb.p2_hi, cb.alpha_hi, t_max, e_max, e_max};
  res.band_in_box = false;
  if (nf.kind == NfKind::eq18 && hi < 1) {
    const double g = widen * hi / (1 - hi);
    const double r = std::sqrt(2 * g) * widen;
    const double ra = nf.alpha_weight > 0 ? r / std::sqrt(nf.alpha_weight) : kPi;
    const ProveBox band_box{{nf.z_goal[0] - r, nf.z_goal[1] - r, nf.z_goal[2] - ra, 0, 0, 0},
                            {nf.z_goal[0] + r, nf.z_goal[1] + r, nf.z_goal[2] + ra, 0, 0, 0}};
    res.band_in_box = true;
    for (std::size_t i = 0; i < 3; ++i) {
      if (band_box.lo[i] < d.lo[i] || band_box.hi[i] > d.hi[i]) res.band_in_box = false;
      d.lo[i] = std::max(d.lo[i], band_box.lo[i]);
      d.hi[i] = std::min(d.hi[i], band_box.hi[i]);
    }
  }
  res.domain = d;
  ProveQ width0;
  for (std::size_t i = 0; i < 6; ++i) width0[i] = d.hi[i] - d.lo[i];

  const double inf = std::numeric_limits<double>::infinity();
  res.fore = res.both = inf;
  // Depth first: the stack stays as deep as the splits.
  std::vector<ProveBox> stack{d};
  const auto share_of = [&](const ProveBox& b) {
    double s = 0;
    for (std::size_t i = 0; i < 4; ++i) s = std::max(s, (b.hi[i] - b.lo[i]) / width0[i]);
    return s;
  };
  const auto keep = [&](const ProveBox& b) {
    ++res.undecided;
    if (res.undecided_boxes.size() < spec.keep_undecided) res.undecided_boxes.push_back(b);
  };
  // Where to split: the widest of (p1, p2, alpha, theta_r) relative to the first box. The
  // velocity coordinates are never split: each box's bound holds over its whole disc of
  // (e_par, e3) (docs/certify.md, "Proof").
  const auto split_axis = [&](const ProveBox& b) {
    std::size_t best = 0;
    double w = -1;
    for (std::size_t i = 0; i < 4; ++i)
      if ((b.hi[i] - b.lo[i]) / width0[i] > w) {
        w = (b.hi[i] - b.lo[i]) / width0[i];
        best = i;
      }
    return best;
  };
  const auto split = [&](const ProveBox& b, std::size_t i, ProveBox& l, ProveBox& r) {
    l = r = b;
    const double mid = 0.5 * (b.lo[i] + b.hi[i]);
    l.hi[i] = mid;
    r.lo[i] = mid;
  };
  // The negative boxes of least ratio, to tighten D after the proof.
  using Leaf = std::pair<double, ProveBox>;
  const auto by_ratio = [](const Leaf& a, const Leaf& b) { return a.first > b.first; };
  std::priority_queue<Leaf, std::vector<Leaf>, decltype(by_ratio)> worst(by_ratio);
  double both_min = inf, unqueued = inf;
  constexpr std::size_t kMaxLeaves = 2000000;
  while (!stack.empty()) {
    if ((res.boxes & 63) == 0 && elapsed() > spec.budget) {
      res.timed_out = true;
      break;
    }
    const ProveBox b = stack.back();
    stack.pop_back();
    ++res.boxes;
    const double share = share_of(b);
    if (share < res.smallest_share) {
      res.smallest_share = share;
      res.smallest = b;
    }
    const BoxEnclosure e = enclose(cert, spec, b);
    if (e.kind == BoxEnclosure::Kind::outside) {
      ++res.outside;
      continue;
    }
    if (e.kind == BoxEnclosure::Kind::negative) {
      ++res.negative;
      res.fore = std::min(res.fore, e.ratio_fore);
      both_min = std::min(both_min, e.ratio_both);
      // Memory stays bounded: beyond kMaxLeaves the boxes only lower `unqueued`, and D can
      // never be raised above it.
      if (worst.size() < kMaxLeaves)
        worst.push({e.ratio_fore, b});
      else
        unqueued = std::min(unqueued, e.ratio_fore);
      continue;
    }
    if (share < spec.min_share) {
      keep(b);
      continue;
    }
    ProveBox l, r;
    split(b, split_axis(b), l, r);
    stack.push_back(r);
    stack.push_back(l);
  }
  for (const ProveBox& b : stack) keep(b);
  res.proved = !res.timed_out && res.undecided == 0;
  res.both = both_min;
  // Tightening D: the box of least ratio split again while the budget lasts (at most 20,000
  // splits), its halves' ratios replacing its own; D stays the least over every negative box.
  if (res.proved) {
    for (int n = 0; n < 20000 && !worst.empty() && elapsed() < spec.budget; ++n) {
      const Leaf top = worst.top();
      if (top.first >= unqueued) break;
      if (share_of(top.second) < spec.min_share) break;
      ProveBox l, r;
      split(top.second, split_axis(top.second), l, r);
      const BoxEnclosure el = enclose(cert, spec, l), er = enclose(cert, spec, r);
      // A half that is undecided alone keeps the parent's bound, which holds for it.
      std::vector<Leaf> next;
      bool fine = true;
      for (const auto& [h, eh] : {std::pair{l, el}, std::pair{r, er}}) {
        if (eh.kind == BoxEnclosure::Kind::outside) continue;
        if (eh.kind == BoxEnclosure::Kind::negative)
          next.push_back({eh.ratio_fore, h});
        else
          fine = false;
      }
      if (!fine) break;
      worst.pop();
      for (const Leaf& x : next) worst.push(x);
      res.boxes += 2;
    }
    // Every negative box of the current cover is in the queue or below `unqueued`.
    res.fore = std::min(unqueued, worst.empty() ? inf : worst.top().first);
  }
  res.seconds = elapsed();
  return res;
}

}  // namespace panservo
