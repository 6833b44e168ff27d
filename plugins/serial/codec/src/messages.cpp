#include "panservo/serial/messages.hpp"

#include <bit>
#include <cmath>

namespace panservo::wire {

void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
bool put_f32(std::uint8_t* p, float v) {
  const bool finite = std::isfinite(v);
  put_u32(p, std::bit_cast<std::uint32_t>(finite ? v : 0.0f));
  return finite;
}
std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
float get_f32(const std::uint8_t* p) {
  return std::bit_cast<float>(get_u32(p));
}

namespace {

// Writes n floats from `v`; true when all were finite.
bool put_floats(std::uint8_t* p, const float* v, int n) {
  bool ok = true;
  for (int i = 0; i < n; ++i) ok = put_f32(p + 4 * i, v[i]) && ok;
  return ok;
}
// Reads n floats; a non-finite one (from a faulty peer) reads as 0 and the result is false.
bool get_floats(const std::uint8_t* p, float* v, int n) {
  bool ok = true;
  for (int i = 0; i < n; ++i) {
    v[i] = get_f32(p + 4 * i);
    if (!std::isfinite(v[i])) {
      v[i] = 0;
      ok = false;
    }
  }
  return ok;
}
bool finite3(const std::array<float, 3>& a) {
  return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]);
}

// The sensors' block of MEASUREMENT and TELEMETRY at p: y[3], ydot[3], theta, thetadot.
// Written, a landmark or a heading with a value that is not finite goes as missing (its flag
// cleared); read, such a value reads as 0 with its flag cleared.
template <class M>
std::uint8_t sensor_flags(const M& m) {
  std::uint8_t f = m.flags;
  if (!finite3(m.y) || !finite3(m.ydot)) f &= static_cast<std::uint8_t>(~kMeasLandmark);
  if (!std::isfinite(m.theta) || !std::isfinite(m.thetadot))
    f &= static_cast<std::uint8_t>(~kMeasHeading);
  return f;
}
template <class M>
void put_sensors(std::uint8_t* p, const M& m) {
  put_floats(p, m.y.data(), 3);
  put_floats(p + 12, m.ydot.data(), 3);
  put_f32(p + 24, m.theta);
  put_f32(p + 28, m.thetadot);
}
template <class M>
void get_sensors(const std::uint8_t* p, M& m) {
  bool land = get_floats(p, m.y.data(), 3);
  land = get_floats(p + 12, m.ydot.data(), 3) && land;
  float h[2];
  const bool head = get_floats(p + 24, h, 2);
  m.theta = h[0];
  m.thetadot = h[1];
  if (!land) m.flags &= static_cast<std::uint8_t>(~kMeasLandmark);
  if (!head) m.flags &= static_cast<std::uint8_t>(~kMeasHeading);
}

}  // namespace

// HELLO: 0 version, 1 role, 2 flags, 3 reserved, 4 schema, 8 period_us.
void Hello::put(std::uint8_t* p) const {
  p[0] = version;
  p[1] = static_cast<std::uint8_t>(role);
  p[2] = flags;
  p[3] = 0;
  put_u32(p + 4, schema);
  put_u32(p + 8, period_us);
}
bool Hello::get(const std::uint8_t* p, std::size_t n, Hello& m) {
  if (n != kSize || p[1] > 1) return false;
  m.version = p[0];
  m.role = static_cast<Role>(p[1]);
  m.flags = p[2];
  m.schema = get_u32(p + 4);
  m.period_us = get_u32(p + 8);
  return true;
}

// MEASUREMENT: 0 t_us, 4 flags, 5 y[3], 17 ydot[3], 29 theta, 33 thetadot.
void MeasurementMsg::put(std::uint8_t* p) const {
  put_u32(p, t_us);
  p[4] = sensor_flags(*this);
  put_sensors(p + 5, *this);
}
bool MeasurementMsg::get(const std::uint8_t* p, std::size_t n, MeasurementMsg& m) {
  if (n != kSize) return false;
  m.t_us = get_u32(p);
  m.flags = p[4];
  get_sensors(p + 5, m);
  return true;
}

// COMMAND: 0 meas_seq, 2 flags, 3 v1, 7 v3, 11 u2, 15 expiry_ms.
void CommandMsg::put(std::uint8_t* p) const {
  const bool finite = std::isfinite(v1) && std::isfinite(v3) && std::isfinite(u2);
  const bool brake = !finite || (flags & kCmdBrake);
  put_u16(p, meas_seq);
  p[2] = static_cast<std::uint8_t>(brake ? (flags | kCmdBrake) : flags);
  put_f32(p + 3, brake ? 0.0f : v1);
  put_f32(p + 7, brake ? 0.0f : v3);
  put_f32(p + 11, brake ? 0.0f : u2);
  put_u16(p + 15, expiry_ms);
}
bool CommandMsg::get(const std::uint8_t* p, std::size_t n, CommandMsg& m) {
  if (n != kSize) return false;
  m.meas_seq = get_u16(p);
  m.flags = p[2];
  float v[3];
  if (!get_floats(p + 3, v, 3)) m.flags |= kCmdBrake;
  if (m.flags & kCmdBrake) v[0] = v[1] = v[2] = 0;
  m.v1 = v[0];
  m.v3 = v[1];
  m.u2 = v[2];
  m.expiry_ms = get_u16(p + 15);
  return true;
}

// HEARTBEAT: 0 time_us, 4 echo_us, 8 echo_age_us, 12 state.
void Heartbeat::put(std::uint8_t* p) const {
  put_u32(p, time_us);
  put_u32(p + 4, echo_us);
  put_u32(p + 8, echo_age_us);
  p[12] = state;
}
bool Heartbeat::get(const std::uint8_t* p, std::size_t n, Heartbeat& m) {
  if (n != kSize) return false;
  m.time_us = get_u32(p);
  m.echo_us = get_u32(p + 4);
  m.echo_age_us = get_u32(p + 8);
  m.state = p[12];
  return true;
}

// ESTOP: 0 action, 1 reason.
void Estop::put(std::uint8_t* p) const {
  p[0] = static_cast<std::uint8_t>(action);
  p[1] = static_cast<std::uint8_t>(reason);
}
bool Estop::get(const std::uint8_t* p, std::size_t n, Estop& m) {
  if (n != kSize || p[0] > 1) return false;
  m.action = static_cast<EstopAction>(p[0]);
  m.reason = static_cast<EstopReason>(p[1]);
  return true;
}

// TELEMETRY: 0 t_us, 4 flags, 5 status, then 18 floats from offset 6.
void Telemetry::put(std::uint8_t* p) const {
  const float state[10] = {p1, p2, alpha, u1, alphadot, v1, v3, u2, phi, eta};
  std::uint8_t f = sensor_flags(*this);
  if (!std::isfinite(phi) || !std::isfinite(eta)) f &= static_cast<std::uint8_t>(~kTelPhi);
  if (!std::isfinite(v1) || !std::isfinite(v3) || !std::isfinite(u2)) f |= kTelBrake;
  put_u32(p, t_us);
  p[4] = f;
  p[5] = status;
  put_sensors(p + 6, *this);
  put_floats(p + 38, state, 10);
}
bool Telemetry::get(const std::uint8_t* p, std::size_t n, Telemetry& m) {
  if (n != kSize) return false;
  m.t_us = get_u32(p);
  m.flags = p[4];
  m.status = p[5];
  get_sensors(p + 6, m);
  float s[10];
  get_floats(p + 38, s, 10);
  m.p1 = s[0];
  m.p2 = s[1];
  m.alpha = s[2];
  m.u1 = s[3];
  m.alphadot = s[4];
  m.v1 = s[5];
  m.v3 = s[6];
  m.u2 = s[7];
  m.phi = s[8];
  m.eta = s[9];
  return true;
}

// PARAMS: the reals (f32), the choices (u8), zeros to a multiple of 4 (messages.hpp).
void Params::put(std::uint8_t* p) const {
  put_floats(p, reals.data(), static_cast<int>(layout.reals));
  std::uint8_t* c = p + 4 * layout.reals;
  for (std::size_t i = 0; i < layout.choices; ++i) c[i] = choices[i];
  for (std::size_t i = 4u * layout.reals + layout.choices; i < layout.size(); ++i) p[i] = 0;
}
bool Params::get(const std::uint8_t* p, std::size_t n, Params& m) {
  if (n != m.layout.size() || m.layout.reals > kMaxReals || m.layout.choices > kMaxChoices)
    return false;
  for (std::size_t i = 0; i < m.layout.reals; ++i) m.reals[i] = get_f32(p + 4 * i);
  const std::uint8_t* c = p + 4 * m.layout.reals;
  for (std::size_t i = 0; i < m.layout.choices; ++i) m.choices[i] = c[i];
  return true;
}

// ACK: 0 acked_seq, 2 acked_type, 3 result.
void Ack::put(std::uint8_t* p) const {
  put_u16(p, acked_seq);
  p[2] = static_cast<std::uint8_t>(acked_type);
  p[3] = static_cast<std::uint8_t>(result);
}
bool Ack::get(const std::uint8_t* p, std::size_t n, Ack& m) {
  if (n != kSize) return false;
  m.acked_seq = get_u16(p);
  m.acked_type = static_cast<MsgType>(p[2]);
  m.result = static_cast<AckResult>(p[3]);
  return true;
}

}  // namespace panservo::wire
