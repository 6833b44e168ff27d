// Messages with every field set, for the codec's round trip and the fuzzer's seeds.
#pragma once

#include "panservo/serial/messages.hpp"

namespace panservo::wire {

inline MeasurementMsg sample_measurement() {
  MeasurementMsg m;
  m.t_us = 0xFEDCBA98u;
  m.flags = kMeasLandmark | kMeasHeading;
  m.y = {-0.5f, 0.01f, 0.5f};
  m.ydot = {1e-3f, -2.5f, 3.25f};
  m.theta = -7.0f;
  m.thetadot = 0.125f;
  return m;
}

inline CommandMsg sample_command() {
  CommandMsg c;
  c.meas_seq = 65535;
  c.v1 = 0.25f;
  c.v3 = -1.5f;
  c.u2 = 2.0f;
  c.expiry_ms = 150;
  return c;
}

}  // namespace panservo::wire
