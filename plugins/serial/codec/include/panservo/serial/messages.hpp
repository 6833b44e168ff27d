// The messages of the serial link and their fixed little-endian payload layouts
// (docs/protocol.md, "Messages", gives every offset). Each message struct has its type, its
// payload size, put() to write the payload and get() to read one.
//
// No encoder here ever writes a NaN or an infinity: a non-finite float goes out as 0 and the
// message says the value is unusable (a validity bit cleared, or the brake flag set).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "panservo/serial/frame.hpp"

namespace panservo::wire {

// The layouts below, in words: kSchemaHead, then "PARAMS=" and the PARAMS fields the
// parameter table gives (serial/params_wire.hpp builds the whole text), then kSchemaTail. Its
// FNV-1a hash is HELLO's schema hash, so two ends built from different layouts refuse each
// other.
inline constexpr char kSchemaHead[] =
    "panservo-link/1;"
    "HELLO=u8 version,u8 role,u8 flags,u8 reserved,u32 schema,u32 period_us;"
    "MEASUREMENT=u32 t_us,u8 flags,f32 y[3],f32 ydot[3],f32 theta,f32 thetadot;"
    "COMMAND=u16 meas_seq,u8 flags,f32 v1,f32 v3,f32 u2,u16 expiry_ms;"
    "HEARTBEAT=u32 time_us,u32 echo_us,u32 echo_age_us,u8 state;"
    "ESTOP=u8 action,u8 reason;"
    "TELEMETRY=u32 t_us,u8 flags,u8 status,f32 y[3],f32 ydot[3],f32 theta,f32 thetadot,"
    "f32 p1,f32 p2,f32 alpha,f32 u1,f32 alphadot,f32 v1,f32 v3,f32 u2,f32 phi,f32 eta;";
inline constexpr char kSchemaTail[] = ";ACK=u16 acked_seq,u8 acked_type,u8 result";

// FNV-1a, continued from h.
constexpr std::uint32_t fnv1a32(const char* s, std::uint32_t h = 2166136261u) {
  for (; *s; ++s) h = (h ^ static_cast<std::uint8_t>(*s)) * 16777619u;
  return h;
}

enum class Role : std::uint8_t { host = 0, robot = 1 };

// HELLO flags.
inline constexpr std::uint8_t kHelloOnboard = 0x01;  // the robot runs the controller itself
inline constexpr std::uint8_t kHelloReply = 0x02;    // an answer to the peer's HELLO

struct Hello {
  static constexpr MsgType kType = MsgType::hello;
  static constexpr std::size_t kSize = 12;
  std::uint8_t version = kProtocolVersion;
  Role role = Role::host;
  std::uint8_t flags = 0;
  std::uint32_t schema = 0;     // the schema hash (params_wire.hpp: link_schema_hash())
  std::uint32_t period_us = 0;  // robot: its measurement (or telemetry) period; host: 0
  void put(std::uint8_t* p) const;
  static bool get(const std::uint8_t* p, std::size_t n, Hello& m);
};

// MEASUREMENT flags.
inline constexpr std::uint8_t kMeasLandmark = 0x01;  // y and ydot are usable
inline constexpr std::uint8_t kMeasHeading = 0x02;   // theta and thetadot are usable

struct MeasurementMsg {
  static constexpr MsgType kType = MsgType::measurement;
  static constexpr std::size_t kSize = 37;
  std::uint32_t t_us = 0;  // robot clock, wraps every 2^32 us (71.6 min)
  std::uint8_t flags = 0;
  std::array<float, 3> y{}, ydot{};
  float theta = 0, thetadot = 0;
  void put(std::uint8_t* p) const;
  static bool get(const std::uint8_t* p, std::size_t n, MeasurementMsg& m);
};

// COMMAND flags.
inline constexpr std::uint8_t kCmdBrake = 0x01;  // the safe command: brake to a stop

struct CommandMsg {
  static constexpr MsgType kType = MsgType::command;
  static constexpr std::size_t kSize = 17;
  std::uint16_t meas_seq = 0;  // sequence number of the MEASUREMENT this answers
  std::uint8_t flags = 0;
  float v1 = 0, v3 = 0, u2 = 0;
  std::uint16_t expiry_ms = 0;  // apply for at most this long after arrival; 0: robot default
  void put(std::uint8_t* p) const;
  static bool get(const std::uint8_t* p, std::size_t n, CommandMsg& m);
};

// HEARTBEAT state bits.
inline constexpr std::uint8_t kStateEstop = 0x01;     // robot: e-stop latched; host: requested
inline constexpr std::uint8_t kStateWatchdog = 0x02;  // robot: braking, no valid command
inline constexpr std::uint8_t kStateOnboard = 0x04;   // robot: its own controller drives
inline constexpr std::uint8_t kStateSession = 0x08;   // the peer's HELLO was accepted

struct Heartbeat {
  static constexpr MsgType kType = MsgType::heartbeat;
  static constexpr std::size_t kSize = 13;
  std::uint32_t time_us = 0;      // sender's clock when sent
  std::uint32_t echo_us = 0;      // time_us of the last HEARTBEAT received from the peer
  std::uint32_t echo_age_us = 0;  // how long ago that one arrived (0 when none yet)
  std::uint8_t state = 0;
  void put(std::uint8_t* p) const;
  static bool get(const std::uint8_t* p, std::size_t n, Heartbeat& m);
};

enum class EstopAction : std::uint8_t { release = 0, engage = 1 };
enum class EstopReason : std::uint8_t { operator_request = 1, link_lost = 2, host_exit = 3 };

struct Estop {
  static constexpr MsgType kType = MsgType::estop;
  static constexpr std::size_t kSize = 2;
  EstopAction action = EstopAction::engage;
  EstopReason reason = EstopReason::operator_request;
  void put(std::uint8_t* p) const;
  static bool get(const std::uint8_t* p, std::size_t n, Estop& m);
};

// TELEMETRY flags: kMeasLandmark, kMeasHeading as in MEASUREMENT, and:
inline constexpr std::uint8_t kTelBrake = 0x04;     // the command applied is the safe one
inline constexpr std::uint8_t kTelEstop = 0x08;     // e-stop latched
inline constexpr std::uint8_t kTelWatchdog = 0x10;  // watchdog braking
inline constexpr std::uint8_t kTelPhi = 0x20;       // phi and eta are usable

struct Telemetry {
  static constexpr MsgType kType = MsgType::telemetry;
  static constexpr std::size_t kSize = 78;
  std::uint32_t t_us = 0;
  std::uint8_t flags = 0;
  std::uint8_t status = 0;  // the onboard controller's Status (core/types.hpp)
  std::array<float, 3> y{}, ydot{};
  float theta = 0, thetadot = 0;
  float p1 = 0, p2 = 0, alpha = 0, u1 = 0, alphadot = 0;  // the robot's state estimate
  float v1 = 0, v3 = 0, u2 = 0;                           // the command it applies
  float phi = 0, eta = 0;
  void put(std::uint8_t* p) const;
  static bool get(const std::uint8_t* p, std::size_t n, Telemetry& m);
};

// PARAMS carries the parameter table's PARAMS entries (core/params.hpp, flag kWire): the real
// ones as f32 in table order, then the choices as u8 (their index), then zero bytes up to a
// multiple of 4. The codec knows only the counts; the robot library fills them from the table
// (serial/params_wire.hpp).
struct ParamsLayout {
  std::uint8_t reals = 0, choices = 0;
  constexpr std::size_t size() const { return (4u * reals + choices + 3u) / 4u * 4u; }
};

struct Params {
  static constexpr MsgType kType = MsgType::params;
  static constexpr std::size_t kMaxReals = 16, kMaxChoices = 16;
  ParamsLayout layout;
  std::array<float, kMaxReals> reals{};
  std::array<std::uint8_t, kMaxChoices> choices{};
  std::size_t size() const { return layout.size(); }
  void put(std::uint8_t* p) const;
  // Reads a payload laid out as m.layout (set it first); false when the length differs.
  static bool get(const std::uint8_t* p, std::size_t n, Params& m);
};
static_assert(ParamsLayout{Params::kMaxReals, Params::kMaxChoices}.size() <= kMaxPayload);

enum class AckResult : std::uint8_t { accepted = 0, rejected = 1 };

struct Ack {
  static constexpr MsgType kType = MsgType::ack;
  static constexpr std::size_t kSize = 4;
  std::uint16_t acked_seq = 0;
  MsgType acked_type = MsgType::params;
  AckResult result = AckResult::accepted;
  void put(std::uint8_t* p) const;
  static bool get(const std::uint8_t* p, std::size_t n, Ack& m);
};

static_assert(Telemetry::kSize <= kMaxPayload);
static_assert(wire_size(MeasurementMsg::kSize) == 46 && wire_size(CommandMsg::kSize) == 26);

// A message's payload size: fixed (M::kSize) or, for PARAMS, its layout's.
template <class M>
constexpr std::size_t payload_size(const M& m) {
  if constexpr (requires { m.size(); })
    return m.size();
  else
    return M::kSize;
}

// Reads a frame's payload as message M; false when the type or the length does not match.
template <class M>
bool decode(const Frame& f, M& m) {
  return f.type == M::kType && M::get(f.payload.data(), f.length, m);
}

// Numbers the frames one end sends: every frame, whatever its type, takes the next sequence
// number (docs/protocol.md, "Sequence numbers").
class Encoder {
 public:
  // Writes the wire bytes of `m` into `out` (room for kMaxWire); returns their count.
  template <class M>
  std::size_t encode(const M& m, std::uint8_t* out) {
    std::uint8_t payload[kMaxPayload];
    m.put(payload);
    return encode_frame(M::kType, seq_++, payload, payload_size(m), out);
  }
  // The sequence number the next frame will carry.
  std::uint16_t next_seq() const { return seq_; }

 private:
  std::uint16_t seq_ = 0;
};

// Little-endian field access, shared by the layouts and by tests.
void put_u16(std::uint8_t* p, std::uint16_t v);
void put_u32(std::uint8_t* p, std::uint32_t v);
// Writes v, or 0 when v is not finite; returns whether v was finite.
bool put_f32(std::uint8_t* p, float v);
std::uint16_t get_u16(const std::uint8_t* p);
std::uint32_t get_u32(const std::uint8_t* p);
float get_f32(const std::uint8_t* p);

}  // namespace panservo::wire
