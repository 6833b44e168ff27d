#include "panservo/core/controller.hpp"

#include <Eigen/LU>
#include <cmath>

namespace panservo {

namespace {

bool finite(const Vec3& v) {
  return v.allFinite();
}

ControllerOutput safe(Status why) {
  ControllerOutput o;
  o.cmd = Controller::safe_command();
  o.status = why;
  return o;
}

}  // namespace

Controller::Controller(const SensorModel& sensor, const NfParams& nf,
                       const ControllerConfig& config, double upsilon2)
    : sensor_(sensor), nf_(nf), config_(config), upsilon2_(upsilon2) {}

ControllerOutput Controller::evaluate(const Measurement& m) const {
  if (!m.valid) return safe(Status::invalid_measurement);
  if (!finite(m.y) || !finite(m.ydot) || !std::isfinite(m.theta)) return safe(Status::non_finite);
  if (!in_image_simplex(m.y)) return safe(Status::outside_visible);
  const Vec3 z = c_inv(sensor_, m.y);
  // zdot = J(y) ydot with J(y) = Dc(c^-1(y))^-1, from the z already inverted; phi_z reads the
  // same feature frame.
  const FeatureFrame<double> f = feature_frame(sensor_, z[0], z[1], z[2]);
  return evaluate_task(z, Dc(sensor_, f).inverse() * m.ydot, m.theta, f);
}

ControllerOutput Controller::evaluate_task(const Vec3& z, const Vec3& zdot, double theta) const {
  return evaluate_task(z, zdot, theta, feature_frame(sensor_, z[0], z[1], z[2]));
}

ControllerOutput Controller::evaluate_task(const Vec3& z, const Vec3& zdot, double theta,
                                           const FeatureFrame<double>& frame) const {
  if (!finite(z) || !finite(zdot) || !std::isfinite(theta)) return safe(Status::non_finite);
  const NfEval nav = phi_z(sensor_, nf_, z, frame);
  if (!nav.inside) return safe(Status::outside_visible);
  const Gains& k = config_.gains;

  ControllerOutput o;
  o.status = Status::ok;
  o.z = z;
  o.zdot = zdot;
  o.phi = nav.phi;
  o.beta = nav.beta;
  o.f = -nav.grad;              // f = -grad_z phi_z
  const Mat3 Df = -nav.hess;    // Df = -Hessian of phi_z
  const Vec3 fdot = Df * zdot;  // fdot = Df zdot
  o.fdot = fdot;
  o.e = zdot - o.f;

  // Eq. 5 on Pf = (f1, f2), with angle(Pf) lifted to the branch nearest the last one.
  const Vec2 Pf = o.f.head<2>();
  const double r2 = Pf.squaredNorm(), e2 = k.eps_angle * k.eps_angle;
  double ang = std::atan2(Pf[1], Pf[0]);
  if (config_.angle == AngleMode::lifted && has_angle_)
    ang += 2 * kPi * std::round((angle_ - ang) / (2 * kPi));
  o.angle_Pf = ang;
  const double scale = r2 / (r2 + e2);
  o.phi_dir = r2 > 0 ? scale * ang : 0.0;

  o.theta_r = wrap_angle(theta - o.phi_dir);  // eq. 6
  const double s = std::sin(o.theta_r);
  o.eta0 = 1 - std::cos(o.theta_r);

  // phidot = d(phi_dir)/dPf . Pfdot, with d(phi_dir)/dPf = 2 e2 ang Pf / (r2 + e2)^2
  // + (-f2, f1) / (r2 + e2).
  const double q = r2 + e2;
  const Vec2 dphi = (2 * e2 * ang / (q * q)) * Pf + Vec2(-Pf[1], Pf[0]) / q;
  o.phidot = dphi.dot(fdot.head<2>());
  double u2;
  if (config_.orientation == Orientation::smooth) {
    u2 = o.phidot - k.k0 * s;  // eq. 7
  } else {
    u2 = std::abs(o.theta_r) < kPi / 2 ? -k.k0 * s : k.k0 * s;
  }

  const Vec3 d = config_.graph_error == GraphError::feedforward
                     ? Vec3(fdot + o.f - k.k1 * o.e)    // eq. 9, -Dphi = f
                     : Vec3(k.kp * o.f - k.kd * zdot);  // Section III-B
  const double ct = std::cos(theta), st = std::sin(theta);
  o.cmd = {ct * d[0] + st * d[1], d[2], u2, false};  // eq. 10

  o.eta1 = o.phi + 0.5 * o.e.squaredNorm();  // Proposition 1
  o.eta = upsilon2_ * o.eta0 + o.eta1;
  if (!std::isfinite(o.cmd.v1) || !std::isfinite(o.cmd.v3) || !std::isfinite(o.cmd.u2))
    return safe(Status::non_finite);
  return o;
}

void Controller::commit(const ControllerOutput& out) {
  if (out.status != Status::ok) return;
  angle_ = out.angle_Pf;
  has_angle_ = true;
}

}  // namespace panservo
