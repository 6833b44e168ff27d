// Between the core's value types and the wire messages (float32, microsecond clocks).
#pragma once

#include <cmath>
#include <cstdint>

#include "panservo/core/controller.hpp"
#include "panservo/serial/messages.hpp"

namespace panservo::serial {

// Seconds to the wire's wrapping microsecond clock.
inline std::uint32_t to_us(double t) {
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(std::llround(t * 1e6)));
}

inline wire::MeasurementMsg to_wire(const Measurement& m, double thetadot) {
  wire::MeasurementMsg w;
  w.t_us = to_us(m.t);
  w.flags = wire::kMeasHeading | (m.valid ? wire::kMeasLandmark : 0);
  for (int i = 0; i < 3; ++i) {
    w.y[i] = static_cast<float>(m.y[i]);
    w.ydot[i] = static_cast<float>(m.ydot[i]);
  }
  w.theta = static_cast<float>(m.theta);
  w.thetadot = static_cast<float>(thetadot);
  return w;
}

// The core's measurement at host time t: valid only when both the landmark and the heading
// are.
inline Measurement from_wire(const wire::MeasurementMsg& w, double t) {
  Measurement m;
  m.t = t;
  for (int i = 0; i < 3; ++i) {
    m.y[i] = w.y[i];
    m.ydot[i] = w.ydot[i];
  }
  m.theta = w.theta;
  m.valid = (w.flags & wire::kMeasLandmark) && (w.flags & wire::kMeasHeading);
  return m;
}

inline wire::CommandMsg to_wire(const Command& c, std::uint16_t meas_seq, double expiry) {
  wire::CommandMsg w;
  w.meas_seq = meas_seq;
  w.flags = c.brake ? wire::kCmdBrake : 0;
  w.v1 = static_cast<float>(c.v1);
  w.v3 = static_cast<float>(c.v3);
  w.u2 = static_cast<float>(c.u2);
  const double ms = std::round(expiry * 1000.0);
  w.expiry_ms = static_cast<std::uint16_t>(ms < 0 ? 0 : (ms > 65535 ? 65535 : ms));
  return w;
}

inline Command from_wire(const wire::CommandMsg& w) {
  if (w.flags & wire::kCmdBrake) return Controller::safe_command();
  return {w.v1, w.v3, w.u2, false};
}

}  // namespace panservo::serial
