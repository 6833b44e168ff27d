// certify --prove: etadot bounded over boxes with Boost.Interval, branch and bound on the band
// (docs/certify.md, "Proof"). The navigation function's gradient and Hessian come from the
// core's templates (feature_frame, sensor_map, beta, gamma, phi_of) instantiated on a
// second-order jet whose scalar is an interval; the same code with a double scalar gives the
// point values the split heuristic uses.
#include "panservo/app/prove.hpp"

#include <algorithm>
#include <bit>
#include <boost/numeric/interval.hpp>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <limits>
#include <mutex>
#include <queue>
#include <string>
#include <thread>
#include <type_traits>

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

// Boost.Interval's arithmetic, its rounding policy's primitives rounded outward without changing
// the hardware's mode: IEEE 754's + - * / and sqrt are correctly rounded, so in round-to-nearest
// a result is within half a unit in the last place of the exact one, and the next double below
// (above) it is a lower (upper) bound of the exact result (std::nextafter; an overflow to inf
// gives DBL_MAX below it, still a lower bound). The mode stays nearest throughout, so the
// double arithmetic between interval operations (the model's constants the core's templates
// compute, 1 / h and 1 / eps) rounds as the controller's own does, and no mode change is paid
// per operation. Transcendental functions are evaluated in round-to-nearest, then widened.
struct Rounding : bi::rounded_arith_std<double> {
  // std::nextafter(r, +inf) without the library call: the next representation up (IEEE 754
  // doubles of one sign are ordered as their bit patterns).
  static double above(double r) {
    if (!(r < std::numeric_limits<double>::infinity())) return r;  // +inf, NaN
    if (r == 0) return std::numeric_limits<double>::denorm_min();
    const auto b = std::bit_cast<std::uint64_t>(r);
    return std::bit_cast<double>(r > 0 ? b + 1 : b - 1);
  }
  static double below(double r) { return -above(-r); }
  double add_down(double x, double y) { return below(x + y); }
  double add_up(double x, double y) { return above(x + y); }
  double sub_down(double x, double y) { return below(x - y); }
  double sub_up(double x, double y) { return above(x - y); }
  double mul_down(double x, double y) { return below(x * y); }
  double mul_up(double x, double y) { return above(x * y); }
  double div_down(double x, double y) { return below(x / y); }
  double div_up(double x, double y) { return above(x / y); }
  double sqrt_down(double x) { return std::max(0.0, below(std::sqrt(x))); }
  double sqrt_up(double x) { return above(std::sqrt(x)); }
  double int_down(double x) { return std::floor(x); }  // exact
  double int_up(double x) { return std::ceil(x); }
  template <class U>
  double conv_down(const U& v) {
    return below(static_cast<double>(v));
  }
  template <class U>
  double conv_up(const U& v) {
    return above(static_cast<double>(v));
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

bool usable(const I& x) {
  return !boost::numeric::empty(x) && std::isfinite(x.lower()) && std::isfinite(x.upper());
}

// ---- a centred form: an interval over the box tightened by the mean-value theorem ----

// The box's coordinates that the centred form differentiates in: p1, p2, alpha, theta_r.
constexpr std::size_t kN = 4;

// [-r_i, r_i] with r_i >= |x_i - m_i| for every x in the box, m its centre (the evaluating
// thread's box).
thread_local std::array<I, kN> tl_radius{};

// A quantity q over the box: x encloses q at every point of the box, c encloses q at the
// centre m, and d_i encloses dq/dx_i at every point of the box (smooth: q is continuously
// differentiable on the box, so d is its gradient's enclosure). By the mean-value theorem, for x
// in the box q(x) = q(m) + grad q(xi) . (x - m) for some xi on the segment [m, x], which is in the
// box (convex): q(x) is in c + sum_i d_i [-r_i, r_i], and x is intersected with that after each
// operation. Interval parameters (the velocity coordinates, constants) have x = c and d = 0.
struct Cen {
  I x{0.0}, c{0.0};
  std::array<I, kN> d{};
  bool smooth = true;

  Cen() = default;
  Cen(double v) : x(v), c(v) {}  // NOLINT: constants promote implicitly
  explicit Cen(const I& v) : x(v), c(v) {}
  static Cen variable(const I& box, double centre, std::size_t i) {
    Cen r;
    r.x = box;
    r.c = I(centre);
    r.d[i] = I(1.0);
    return r;
  }
};

Cen& tighten(Cen& a) {
  if (!a.smooth) return a;
  I t = a.c;
  for (std::size_t i = 0; i < kN; ++i) t += a.d[i] * tl_radius[i];
  if (usable(t) && boost::numeric::overlap(a.x, t)) a.x = boost::numeric::intersect(a.x, t);
  return a;
}
// f(a) with the enclosures of f at a's box and centre, and of f' over a's box (chain rule).
Cen chain1(const Cen& a, const I& fx, const I& fc, const I& dfx, bool smooth = true) {
  Cen r;
  r.x = fx;
  r.c = fc;
  for (std::size_t i = 0; i < kN; ++i) r.d[i] = dfx * a.d[i];
  r.smooth = a.smooth && smooth && usable(dfx);
  return tighten(r);
}
Cen operator+(const Cen& a, const Cen& b) {
  Cen r;
  r.x = a.x + b.x;
  r.c = a.c + b.c;
  for (std::size_t i = 0; i < kN; ++i) r.d[i] = a.d[i] + b.d[i];
  r.smooth = a.smooth && b.smooth;
  return tighten(r);
}
Cen operator-(const Cen& a) {
  Cen r;
  r.x = -a.x;
  r.c = -a.c;
  for (std::size_t i = 0; i < kN; ++i) r.d[i] = -a.d[i];
  r.smooth = a.smooth;
  return r;
}
Cen operator-(const Cen& a, const Cen& b) {
  Cen r;
  r.x = a.x - b.x;
  r.c = a.c - b.c;
  for (std::size_t i = 0; i < kN; ++i) r.d[i] = a.d[i] - b.d[i];
  r.smooth = a.smooth && b.smooth;
  return tighten(r);
}
Cen operator*(const Cen& a, const Cen& b) {
  Cen r;
  r.x = a.x * b.x;
  r.c = a.c * b.c;
  for (std::size_t i = 0; i < kN; ++i) r.d[i] = a.x * b.d[i] + b.x * a.d[i];
  r.smooth = a.smooth && b.smooth;
  return tighten(r);
}
// (a / b)' = (a' - (a / b) b') / b, with a / b enclosed by the quotient's box.
Cen operator/(const Cen& a, const Cen& b) {
  Cen r;
  r.x = a.x / b.x;
  r.c = a.c / b.c;
  r.smooth = a.smooth && b.smooth && !boost::numeric::zero_in(b.x);
  for (std::size_t i = 0; i < kN; ++i) r.d[i] = (a.d[i] - r.x * b.d[i]) / b.x;
  return r.smooth ? tighten(r) : r;
}
Cen operator+(const Cen& a, double b) {
  Cen r = a;
  r.x = a.x + b;
  r.c = a.c + b;
  return r;
}
Cen operator+(double a, const Cen& b) {
  return b + a;
}
Cen operator-(const Cen& a, double b) {
  return a + (-b);
}
Cen operator-(double a, const Cen& b) {
  return -b + a;
}
Cen operator*(const Cen& a, double b) {
  Cen r;
  r.x = a.x * b;
  r.c = a.c * b;
  for (std::size_t i = 0; i < kN; ++i) r.d[i] = a.d[i] * b;
  r.smooth = a.smooth;
  return r;
}
Cen operator*(double a, const Cen& b) {
  return b * a;
}
Cen sq(const Cen& a) {
  return chain1(a, sq(a.x), sq(a.c), 2.0 * a.x);
}
Cen sin(const Cen& a) {
  return chain1(a, boost::numeric::sin(a.x), boost::numeric::sin(a.c), boost::numeric::cos(a.x));
}
Cen cos(const Cen& a) {
  return chain1(a, boost::numeric::cos(a.x), boost::numeric::cos(a.c), -boost::numeric::sin(a.x));
}
Cen sqrt(const Cen& a) {
  const I r = boost::numeric::sqrt(a.x);
  return chain1(a, r, boost::numeric::sqrt(a.c), 0.5 / r, a.x.lower() > 0);
}
double lower_of(const Cen& x) {
  return x.x.lower();
}
const I& box_of(const Cen& x) {
  return x.x;
}

// The angles of the points of the box X x Y on the branch (-pi, pi]. The angle is continuous off
// the origin and the closed negative x-axis (the branch cut): there it is monotone along each
// edge and a convex set's angles are an arc between two corners, so the hull of the corners'
// angles holds them. A box that meets the cut but not the origin lies in x < 0, where the branch
// is atan2(-y, -x) + pi for y >= 0 and atan2(-y, -x) - pi for y < 0: each of the two is continuous
// on the whole box (`lift` = +1, -1 chooses one), and every point's angle is one of them. A box
// holding the origin gets [-pi, pi].
enum class Branch { smooth, cut, origin };
Branch branch_of(const I& y, const I& x) {
  if (!(x.lower() <= 0 && y.lower() <= 0 && y.upper() >= 0)) return Branch::smooth;
  return x.upper() < 0 ? Branch::cut : Branch::origin;
}
I corner_angles(const I& y, const I& x) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double a : {x.lower(), x.upper()})
    for (double b : {y.lower(), y.upper()}) {
      const double t = std::atan2(b, a);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
  return I(down(lo), up(hi));
}
I angle(const I& y, const I& x, int lift = 0) {
  const double pi_up = bi::constants::pi_upper<double>();
  const I pi(bi::constants::pi_lower<double>(), pi_up);
  switch (branch_of(y, x)) {
    case Branch::smooth:
      if (lift == 0) return boost::numeric::intersect(corner_angles(y, x), I(-pi_up, pi_up));
      break;
    case Branch::cut:
      if (lift != 0) return corner_angles(-y, -x) + (lift > 0 ? pi : -pi);
      break;
    case Branch::origin:
      break;
  }
  return I(-pi_up, pi_up);
}
// The same over a centred form: d angle = (x dy - y dx) / (x^2 + y^2), where the branch is
// continuous on the box.
Cen angle(const Cen& y, const Cen& x, int lift = 0) {
  const Branch b = branch_of(y.x, x.x);
  Cen r;
  r.x = angle(y.x, x.x, lift);
  // The centre's value on the same continuous branch (a point of the box).
  r.c = b == Branch::cut ? corner_angles(-y.c, -x.c) +
                               (lift > 0 ? 1.0 : -1.0) * I(bi::constants::pi_lower<double>(),
                                                           bi::constants::pi_upper<double>())
                         : angle(y.c, x.c, 0);
  const I n = sq(x.x) + sq(y.x);
  r.smooth = x.smooth && y.smooth && b != Branch::origin && (b == Branch::cut) == (lift != 0) &&
             n.lower() > 0;
  for (std::size_t i = 0; i < kN; ++i) r.d[i] = (x.x * y.d[i] - y.x * x.d[i]) / n;
  return r.smooth ? tighten(r) : r;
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
Cen power(const Cen& a, double e) {
  return chain1(a, power(a.x, e), power(a.c, e), e * power(a.x, e - 1), a.x.lower() > 0);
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

struct Eval {
  int visible = 0;  // 1: every state in V, -1: none, 0: not known
  // eta = base + (e_par^2 + e3^2) / 2; etadot = C0 + C1 e_par + C2 e3 + e^T H e with
  // -H >= lambda I (docs/certify.md, "Proof"). Enclosures over the box.
  I base{0.0}, C0{0.0}, C1{0.0}, C2{0.0}, lambda{0.0};
  // visible == 0: a lower bound of eta over the box's states in V (-inf when none is known).
  double eta_floor = -std::numeric_limits<double>::infinity();
  // The centred form's share of each coordinate in the width of the bound's coefficients (C0,
  // C1 and C2, C11 and C12, weighted by the velocity disc's radius), or -1 where the form does
  // not hold (the split then takes the widest coordinate).
  std::array<double, kN> weight{-1.0, -1.0, -1.0, -1.0};
};

// d_i [-r_i, r_i]'s width: how much coordinate i spreads q over the box.
double spread(const Cen& q, std::size_t i) {
  return q.smooth ? (boost::numeric::norm(q.d[i]) * tl_radius[i]).upper() : -1.0;
}

// The coefficients of eta and etadot from phi_z's jet at q, with angle(Pf) on the branch that
// `lift` names (angle above).
template <class S>
void coefficients(const Controller& c, const std::array<S, 6>& q, const J<S>& phi, int lift,
                  Eval& out) {
  using std::cos;
  using std::sin;
  const Gains& k = c.config().gains;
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
  const S ang = angle(f2, f1, lift);
  const S phi_dir = (1.0 - e2 / qd) * ang;
  const S th = phi_dir + q[3];
  // Everything in the heading's frame (B1, b), written so that quantities that are small where
  // the heading follows Pf are computed as such, not as differences of large terms (the
  // dependency problem of interval arithmetic): with Pf = |Pf| (cos a, sin a), a = angle(Pf) on
  // any branch, and theta - a = theta_r - (e2 / qd) a,
  //   B1^T f = |Pf| cos(theta - a),  b^T f = -|Pf| sin(theta - a),
  // and Df's planar block in the frame by the double angle:
  //   B1^T Df B1 = (Df00 + Df11) / 2 + (Df00 - Df11) / 2 cos 2 theta + Df01 sin 2 theta,
  //   b^T Df B1 = (Df11 - Df00) / 2 sin 2 theta + Df01 cos 2 theta.
  const S rP = sqrt(r2);
  const S delta = q[3] - e2 / qd * ang;  // theta - a
  const S fB = rP * cos(delta), fb = -(rP * sin(delta));
  const S c2 = cos(2.0 * th), s2 = sin(2.0 * th);
  const S BB = 0.5 * (Df(0, 0) + Df(1, 1)) + 0.5 * (Df(0, 0) - Df(1, 1)) * c2 + Df(0, 1) * s2;
  const S bB = 0.5 * (Df(1, 1) - Df(0, 0)) * s2 + Df(0, 1) * c2;
  const S ct = cos(th), st = sin(th);
  const S BE = Df(0, 2) * ct + Df(1, 2) * st, bE = Df(1, 2) * ct - Df(0, 2) * st;
  // zdot = (e_par + fB) B1 + (e3 + f3) E3 is affine in (e_par, e3), so are fdot = Df zdot, eq.
  // 7's u2 and b^T fdot, and etadot is a quadratic in (e_par, e3) whose coefficients depend on
  // (z, theta_r) alone: evaluated as such, e_par and e3 each enter once per monomial.
  // phidot = d(phi_dir)/dPf . (fdot1, fdot2) (controller.cpp), with
  // g = d(phi_dir)/dPf = w Pf + (-f2, f1) / qd in the frame: g.B1 = w fB - fb / qd,
  // g.b = w fb + fB / qd; gB = g . (Df B1), gE = g . (Df E3).
  const S w = S(2.0) * e2 * ang / sq(qd);
  const S gB1 = w * fB - fb / qd, gb = w * fb + fB / qd;
  const S gB = gB1 * BB + gb * bB, gE = gB1 * BE + gb * bE;
  const S s = sin(q[3]);
  // u2 = P0 + gB e_par + gE e3 (eq. 7), b^T fdot = Q0 + bB e_par + bE e3.
  const S P0 = fB * gB + f3 * gE - S(k.k0) * s;
  const S Q0 = fB * bB + f3 * bE;
  // etadot = C0 + C1 e_par + C2 e3 + C11 e_par^2 + C12 e_par e3 + C22 e3^2, from
  // -(b^T f) (u1 u2 - b^T fdot) with u1 = e_par + fB; C11 = -k1 - fb gB, C22 = -k1.
  const S U(c.upsilon2());
  const S C0 = -(U * S(k.k0)) * sq(s) - sq(fB) - sq(f3) - fb * (fB * P0 - Q0);
  const S C1 = -fb * (P0 + fB * gB - bB);
  const S C2 = -fb * (fB * gE - bE);
  const S fbgB = fb * gB;
  const S C12 = -fb * gE;
  const S base = U * (1.0 - cos(q[3])) + phi.v + 0.5 * sq(fb);
  out.base = box_of(base);
  out.C0 = box_of(C0);
  out.C1 = box_of(C1);
  out.C2 = box_of(C2);
  // H = [[C11, C12 / 2], [C12 / 2, -k1]]: by Gershgorin, -H >= lambda I with
  // lambda = k1 + min(0, fb gB) - |C12| / 2.
  out.lambda = I(k.k1) + I(std::min(0.0, box_of(fbgB).lower())) - 0.5 * abs(box_of(C12));
  if constexpr (std::is_same_v<S, Cen>) {
    // The spreads of the coefficients and of eta's base (which sets the velocity disc).
    for (std::size_t i = 0; i < kN; ++i) {
      const double parts[] = {spread(C0, i),   spread(C1, i),  spread(C2, i),
                              spread(fbgB, i), spread(C12, i), spread(base, i)};
      double wgt = 0;
      for (double p : parts) wgt = p < 0 || wgt < 0 ? -1.0 : wgt + p;
      out.weight[i] = wgt;
    }
  }
}

// Proposition 1's eta and etadot (smooth orientation, feedforward graph error) at q, in the
// prover's coordinates. With theta_r, e_par and e3 as coordinates (docs/certify.md):
//   eta = Upsilon2 (1 - cos theta_r) + phi + (e_par^2 + (b^T f)^2 + e3^2) / 2,
//   etadot = -Upsilon2 k0 sin^2 theta_r - (B1^T f)^2 - f3^2 - k1 (e_par^2 + e3^2)
//            - (b^T f) (u1 u2 - b^T fdot),
// Appendix II's first line with eq. 9's command and the ideal plant substituted.
template <class S>
Eval evaluate(const Controller& c, const std::array<S, 6>& q) {
  using std::cos;
  Eval out;
  const SensorModel& m = c.sensor();
  const NfParams& nf = c.nf();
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
    I b_hi(1.0);
    for (const S& f : faces) b_hi = b_hi * I(-lower_of(-f));             // sup f
    const I g_lo(std::max(0.0, lower_of(gamma(nf, q[0], q[1], q[2]))));  // gamma >= 0
    const I phi_lo = phi_of(nf, J<I>(g_lo), J<I>(b_hi)).v;
    out.eta_floor = (I(c.upsilon2()) * (1.0 - cos(box_of(q[3]))) + phi_lo +
                     0.5 * (sq(box_of(q[4])) + sq(box_of(q[5]))))
                        .lower();
    return out;
  }
  out.visible = 1;
  const J<S> phi = phi_of(nf, gamma(nf, p1, p2, al), beta(y));
  const I f1 = -box_of(phi.g[0]), f2 = -box_of(phi.g[1]);
  if (branch_of(f2, f1) != Branch::cut) {
    coefficients(c, q, phi, 0, out);
    return out;
  }
  // Pf's box meets the branch cut: each state's angle is on one of the two continuous branches,
  // so its coefficients are in one of the two evaluations' enclosures, and in their hull.
  Eval hi = out, lo = out;
  coefficients(c, q, phi, 1, hi);
  coefficients(c, q, phi, -1, lo);
  out.base = boost::numeric::hull(hi.base, lo.base);
  out.C0 = boost::numeric::hull(hi.C0, lo.C0);
  out.C1 = boost::numeric::hull(hi.C1, lo.C1);
  out.C2 = boost::numeric::hull(hi.C2, lo.C2);
  out.lambda = boost::numeric::hull(hi.lambda, lo.lambda);
  for (std::size_t i = 0; i < kN; ++i)
    out.weight[i] =
        hi.weight[i] < 0 || lo.weight[i] < 0 ? -1.0 : std::max(hi.weight[i], lo.weight[i]);
  return out;
}

// The box's coordinates as centred forms, and the thread's radii set to the box's.
std::array<Cen, 6> centred(const ProveBox& b) {
  std::array<Cen, 6> q;
  for (std::size_t i = 0; i < 6; ++i) {
    const I x(b.lo[i], b.hi[i]);
    if (i >= kN) {
      q[i] = Cen(x);  // a parameter: the velocity coordinates
      continue;
    }
    const double m = 0.5 * (b.lo[i] + b.hi[i]);  // in the box (rounded to nearest)
    const double r = std::max((I(b.hi[i]) - m).upper(), (I(m) - b.lo[i]).upper());
    tl_radius[i] = I(-r, r);
    q[i] = Cen::variable(x, m, i);
  }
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
  const Eval e = evaluate(cert.controller(), centred(box));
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
  r.weight = e.weight;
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

namespace {

// The first box: it holds every state of the band. eta >= Upsilon2 (1 - cos theta_r), so
// |theta_r| <= acos(1 - c_high / Upsilon2); eta >= e_par^2 / 2 and e3^2 / 2, so both are
// below sqrt(2 c_high); and for eq. 18, phi = sigma(gamma (1 + eps / beta)) >= sigma(gamma),
// so gamma < c_high / (1 - c_high). Each is widened by a relative 1e-9. `band_in_box` says
// whether the band's (p1, p2, alpha) lie within the sampled box.
ProveBox first_box(const Certify& cert, const ProveSpec& spec, bool& band_in_box) {
  const Controller& c = cert.controller();
  const NfParams& nf = c.nf();
  const double U = c.upsilon2();
  const double hi = spec.band_hi;
  const double widen = 1 + 1e-9;
  const double t_max = hi / U >= 2 ? kPi : std::min(kPi, widen * std::acos(1 - hi / U) + 1e-300);
  const double e_max = widen * std::sqrt(2 * hi);
  const CertifyBox& cb = cert.box();
  ProveBox d;
  d.lo = {cb.p1_lo, cb.p2_lo, cb.alpha_lo, -t_max, -e_max, -e_max};
  d.hi = {cb.p1_hi, cb.p2_hi, cb.alpha_hi, t_max, e_max, e_max};
  band_in_box = false;
  if (nf.kind == NfKind::eq18 && hi < 1) {
    const double g = widen * hi / (1 - hi);
    const double r = std::sqrt(2 * g) * widen;
    const double ra = nf.alpha_weight > 0 ? r / std::sqrt(nf.alpha_weight) : kPi;
    const ProveBox band_box{{nf.z_goal[0] - r, nf.z_goal[1] - r, nf.z_goal[2] - ra, 0, 0, 0},
                            {nf.z_goal[0] + r, nf.z_goal[1] + r, nf.z_goal[2] + ra, 0, 0, 0}};
    band_in_box = true;
    for (std::size_t i = 0; i < 3; ++i) {
      if (band_box.lo[i] < d.lo[i] || band_box.hi[i] > d.hi[i]) band_in_box = false;
      d.lo[i] = std::max(d.lo[i], band_box.lo[i]);
      d.hi[i] = std::min(d.hi[i], band_box.hi[i]);
    }
  }
  return d;
}

// The branch and bound over the first box: its boxes, their fates, and the negative boxes of
// least ratio, to tighten D after the proof.
using Clock = std::chrono::steady_clock;

class BoxSearch {
 public:
  // `start`: when the proof began, what its budget counts from.
  BoxSearch(const Certify& cert, const ProveSpec& spec, ProveResult& res, Clock::time_point start)
      : cert_(cert), spec_(spec), res_(res), start_(start), stack_{res.domain} {
    for (std::size_t i = 0; i < 6; ++i) width0_[i] = res.domain.hi[i] - res.domain.lo[i];
  }

  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

  // Workers take boxes from the shared stack (depth first) and push the halves of those they
  // cannot decide. A box's fate and split depend on the box alone, so the tree is the same for
  // any number of workers; only the order differs.
  void run(unsigned n_workers) {
    {
      std::vector<std::jthread> workers;
      for (unsigned i = 1; i < n_workers; ++i) workers.emplace_back([this] { work(); });
      work();
    }
    for (const ProveBox& b : stack_) keep(b);
    res_.proved = !res_.timed_out && res_.undecided == 0;
    res_.both = both_min_;
  }

  // Tightening D: the box of least tolerance (with pan, the smaller of the two) split again
  // while the budget lasts (at most 4,000 splits), its halves' tolerances replacing its own; both
  // figures stay the least over every negative box of the cover.
  void tighten() {
    for (int n = 0; n < 4000 && !worst_.empty() && elapsed() < spec_.budget; ++n) {
      const Leaf top = worst_.top();
      if (top.both >= unqueued_) break;
      if (share_of(top.box) < spec_.min_share) break;
      ProveBox l, r;
      split(top.box, split_axis(top.box, top.weight), l, r);
      const BoxEnclosure el = enclose(cert_, spec_, l), er = enclose(cert_, spec_, r);
      // A half that is undecided alone keeps the parent's tolerances, which hold on it (the
      // centred form is not monotone in the box: a half can be enclosed more loosely).
      std::vector<Leaf> next;
      for (const auto& [h, eh] : {std::pair{l, el}, std::pair{r, er}}) {
        if (eh.kind == BoxEnclosure::Kind::outside) continue;
        if (eh.kind == BoxEnclosure::Kind::negative)
          next.push_back({eh.ratio_both, eh.ratio_fore, h, eh.weight});
        else
          next.push_back({top.both, top.fore, h, top.weight});
      }
      worst_.pop();
      for (const Leaf& x : next) worst_.push(x);
      res_.boxes += 2;
    }
    // Every negative box of the current cover is in the queue or below the unqueued figures;
    // both are the least over the cover, by a scan of the queue.
    res_.both = unqueued_;
    res_.fore = unqueued_fore_;
    for (; !worst_.empty(); worst_.pop()) {
      res_.both = std::min(res_.both, worst_.top().both);
      res_.fore = std::min(res_.fore, worst_.top().fore);
    }
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr std::size_t kMaxLeaves = 2000000;

  // A negative box and its tolerances.
  struct Leaf {
    double both;  // the box's tolerance with pan, |(d, w)|
    double fore;  // and fore-aft, |d|
    ProveBox box;
    std::array<double, 4> weight;
  };
  struct ByRatio {
    bool operator()(const Leaf& a, const Leaf& b) const { return a.both > b.both; }
  };

  double share_of(const ProveBox& b) const {
    double s = 0;
    for (std::size_t i = 0; i < 4; ++i) s = std::max(s, (b.hi[i] - b.lo[i]) / width0_[i]);
    return s;
  }

  void keep(const ProveBox& b) {
    ++res_.undecided;
    if (res_.undecided_boxes.size() < spec_.keep_undecided) res_.undecided_boxes.push_back(b);
  }

  // Where to split: the coordinate that spreads the bound the most over the box (the centred
  // form's |d_i| r_i, BoxEnclosure::weight), or where the form does not hold, the widest of
  // (p1, p2, alpha, theta_r) relative to the first box. The velocity coordinates are never split:
  // each box's bound holds over its whole disc of (e_par, e3) (docs/certify.md, "Proof").
  std::size_t split_axis(const ProveBox& b, const std::array<double, 4>& weight) const {
    std::size_t best = 0;
    double w = -1;
    const bool centred = *std::min_element(weight.begin(), weight.end()) >= 0;
    for (std::size_t i = 0; i < 4; ++i) {
      const double wi = centred ? weight[i] : (b.hi[i] - b.lo[i]) / width0_[i];
      if (wi > w) {
        w = wi;
        best = i;
      }
    }
    return best;
  }

  static void split(const ProveBox& b, std::size_t i, ProveBox& l, ProveBox& r) {
    l = r = b;
    const double mid = 0.5 * (b.lo[i] + b.hi[i]);
    l.hi[i] = mid;
    r.lo[i] = mid;
  }

  // A decided box's account, under the lock.
  void record_negative(const ProveBox& b, const BoxEnclosure& e) {
    ++res_.negative;
    res_.fore = std::min(res_.fore, e.ratio_fore);
    both_min_ = std::min(both_min_, e.ratio_both);
    // Memory stays bounded: beyond kMaxLeaves the boxes only lower `unqueued_`, and D can
    // never be raised above it.
    if (worst_.size() < kMaxLeaves) {
      worst_.push({e.ratio_both, e.ratio_fore, b, e.weight});
    } else {
      unqueued_ = std::min(unqueued_, e.ratio_both);
      unqueued_fore_ = std::min(unqueued_fore_, e.ratio_fore);
    }
  }

  void work() {
    std::unique_lock lock(mu_);
    for (;;) {
      ready_.wait(lock, [&] { return stop_ || !stack_.empty() || busy_ == 0; });
      if (stop_ || stack_.empty()) break;  // stopped, or nothing left and nobody splitting
      if ((res_.boxes & 63) == 0 && elapsed() > spec_.budget) {  // the clock now and then
        res_.timed_out = stop_ = true;
        break;
      }
      const ProveBox b = stack_.back();
      stack_.pop_back();
      ++res_.boxes;
      ++busy_;
      lock.unlock();
      const BoxEnclosure e = enclose(cert_, spec_, b);
      const double share = share_of(b);
      ProveBox l, r;
      const bool halve = e.kind == BoxEnclosure::Kind::undecided && share >= spec_.min_share;
      if (halve) split(b, split_axis(b, e.weight), l, r);
      lock.lock();
      --busy_;
      if (share < res_.smallest_share) {
        res_.smallest_share = share;
        res_.smallest = b;
      }
      if (e.kind == BoxEnclosure::Kind::outside) {
        ++res_.outside;
      } else if (e.kind == BoxEnclosure::Kind::negative) {
        record_negative(b, e);
      } else if (!halve) {
        keep(b);
      } else {
        stack_.push_back(r);
        stack_.push_back(l);
      }
      ready_.notify_all();
    }
    ready_.notify_all();
  }

  const Certify& cert_;
  const ProveSpec& spec_;
  ProveResult& res_;
  const Clock::time_point start_;
  ProveQ width0_;
  std::vector<ProveBox> stack_;  // depth first: the stack stays as deep as the splits
  std::priority_queue<Leaf, std::vector<Leaf>, ByRatio> worst_;
  double both_min_ = kInf, unqueued_ = kInf, unqueued_fore_ = kInf;
  std::mutex mu_;
  std::condition_variable ready_;
  int busy_ = 0;
  bool stop_ = false;
};

}  // namespace

ProveResult prove(const Certify& cert, const ProveSpec& spec) {
  check_prove_spec(cert, spec);
  const Clock::time_point start = Clock::now();
  ProveResult res;
  bool band_in_box = false;
  res.domain = first_box(cert, spec, band_in_box);
  res.band_in_box = band_in_box;
  res.fore = res.both = std::numeric_limits<double>::infinity();
  BoxSearch search(cert, spec, res, start);
  const unsigned n_workers =
      spec.threads > 0 ? spec.threads : std::max(1u, std::thread::hardware_concurrency());
  search.run(n_workers);
  if (res.proved) search.tighten();
  res.seconds = search.elapsed();
  return res;
}

}  // namespace panservo
