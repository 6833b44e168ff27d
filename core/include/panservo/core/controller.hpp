// The visual servo controller, Section II-A, eqs. 5-12 (docs/model.md, "Controller").
#pragma once

#include "panservo/core/nav.hpp"

namespace panservo {

enum class Orientation : std::uint8_t {
  smooth,     // eq. 7: u2 = phidot - k0 s
  nonsmooth,  // Section III-B item 3: u2 = -+k0 s
};
enum class GraphError : std::uint8_t {
  feedforward,  // eq. 9: d = Df zdot + f - k1 e
  pd,           // Section III-B item 2: d = kp f - kd zdot
};
enum class AngleMode : std::uint8_t {
  lifted,  // angle(Pf) continuous in time (default; docs/model.md, "Controller")
  atan2,   // the literal atan2 in (-pi, pi]
};

struct Gains {
  double k0 = 3.0;          // orientation gain, eq. 7
  double k1 = 2.0;          // graph-error gain, eq. 9
  double eps_angle = 0.05;  // saturation of eq. 5
  double kp = 1.0;          // PD variant
  double kd = 2.0;
};

struct ControllerConfig {
  Gains gains;
  Orientation orientation = Orientation::smooth;
  GraphError graph_error = GraphError::feedforward;
  AngleMode angle = AngleMode::lifted;
};

// Everything one evaluation computes; the trace and views read it.
struct ControllerOutput {
  Command cmd;
  Status status = Status::invalid_measurement;
  Vec3 z = Vec3::Zero(), zdot = Vec3::Zero();
  Vec3 f = Vec3::Zero(), e = Vec3::Zero();  // reference field and graph error e = zdot - f
  Vec3 fdot = Vec3::Zero();                 // Df zdot, the field's rate along the motion
  double phi = 1, beta = 0;
  double angle_Pf = 0;  // angle of Pf on the branch in use (the lifted angle's next value)
  double phi_dir = 0;   // eq. 5
  double phidot = 0;    // d(phi_dir)/dt = d(phi_dir)/dPf . (fdot1, fdot2), for either law
  double theta_r = 0, eta0 = 0, eta1 = 0, eta = 0;  // eq. 6, Proposition 1
};

class Controller {
 public:
  Controller(const SensorModel& sensor, const NfParams& nf, const ControllerConfig& config,
             double upsilon2);

  // One evaluation from a measurement: z = c^-1(y), zdot = J(y) ydot. Never returns a
  // non-finite command: on invalid input it gives the safe command and says why.
  ControllerOutput evaluate(const Measurement& m) const;
  // The same from task coordinates (y already inverted).
  ControllerOutput evaluate_task(const Vec3& z, const Vec3& zdot, double theta) const;

  // Accepts an evaluation as this tick's: the lifted angle moves to its angle of Pf.
  // Call once per control tick, not per integrator stage.
  void commit(const ControllerOutput& out);
  // Forgets the lifted angle; the next evaluation starts it at atan2(f2, f1).
  void reset() { has_angle_ = false; }

  void set_gains(const Gains& g) { config_.gains = g; }
  void set_config(const ControllerConfig& c) { config_ = c; }
  void set_nf(const NfParams& nf, double upsilon2) {
    nf_ = nf;
    upsilon2_ = upsilon2;
  }
  const ControllerConfig& config() const { return config_; }
  const NfParams& nf() const { return nf_; }
  const SensorModel& sensor() const { return sensor_; }
  double upsilon2() const { return upsilon2_; }

  // The safe command: brake, stop the pan, no turn.
  static Command safe_command() { return {0, 0, 0, true}; }

 private:
  // evaluate_task with z's feature frame, already computed.
  ControllerOutput evaluate_task(const Vec3& z, const Vec3& zdot, double theta,
                                 const FeatureFrame<double>& frame) const;

  SensorModel sensor_;
  NfParams nf_;
  ControllerConfig config_;
  double upsilon2_;
  bool has_angle_ = false;
  double angle_ = 0;  // last accepted lifted angle of Pf
};

}  // namespace panservo
