// Plain value types shared by the core, the back-ends and the views.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace panservo {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

inline constexpr double kPi = 3.14159265358979323846;

// Wraps an angle into (-pi, pi].
double wrap_angle(double a);

// Full configuration q = (p, theta, alpha) with the velocities of the plant (eqs. 1-4).
struct BodyState {
  double p1 = 0, p2 = 0;  // body (and camera optical centre) position [m]
  double theta = 0;       // heading [rad], unwrapped
  double alpha = 0;       // camera pan angle in world coordinates [rad] (eq. 2)
  double u1 = 0;          // forward speed [m/s]
  double alphadot = 0;    // pan rate [rad/s]

  Vec3 z() const { return {p1, p2, alpha}; }
  // zdot = (u1 cos theta, u1 sin theta, alphadot); satisfies b^T zdot = 0 (eq. 3).
  Vec3 zdot() const;
};

// What a robot back-end measures at one instant.
struct Measurement {
  double t = 0;              // time of the measurement [s]
  Vec3 y = Vec3::Zero();     // image coordinates of the three features
  Vec3 ydot = Vec3::Zero();  // their rates [1/s]
  double theta = 0;          // body heading from the robot's own sensor [rad]
  bool valid = false;        // false when the landmark was not seen
};

// Controller output. When `brake` is set the back-end brings u1 and alphadot to zero with its
// own velocity loop and v1 = v3 = u2 = 0 (the safe command).
struct Command {
  double v1 = 0;  // forward acceleration u1dot [m/s^2]
  double v3 = 0;  // pan acceleration alphaddot [rad/s^2]
  double u2 = 0;  // turn rate thetadot [rad/s]
  bool brake = false;
};

// Why the controller gave the command it gave.
enum class Status : std::uint8_t {
  ok = 0,
  invalid_measurement = 1,  // the back-end flagged the measurement invalid (landmark lost)
  non_finite = 2,           // NaN or infinity in the measurement
  outside_visible = 3,      // y outside the image simplex I (z outside V)
};
const char* to_string(Status s);

}  // namespace panservo
