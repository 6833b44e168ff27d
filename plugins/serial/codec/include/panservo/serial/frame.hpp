// Frames of the serial link (docs/protocol.md, "Framing"): a 5-byte header, a payload of at
// most kMaxPayload bytes and a CRC-16 over both, COBS-encoded and ended by one 0x00 byte.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "panservo/serial/cobs.hpp"

namespace panservo::wire {

inline constexpr std::uint8_t kProtocolVersion = 1;
inline constexpr std::size_t kHeaderSize = 5;  // version, type, seq (u16), payload length
inline constexpr std::size_t kCrcSize = 2;
inline constexpr std::size_t kMaxPayload = 80;
inline constexpr std::size_t kMaxRaw = kHeaderSize + kMaxPayload + kCrcSize;  // 87
inline constexpr std::size_t kMaxEncoded = cobs_max_encoded(kMaxRaw);         // 88
inline constexpr std::size_t kMaxWire = kMaxEncoded + 1;                      // with the 0x00

// On the wire: COBS(raw) then 0x00, raw = header + payload + CRC.
constexpr std::size_t wire_size(std::size_t payload) {
  return cobs_max_encoded(kHeaderSize + payload + kCrcSize) + 1;
}

enum class MsgType : std::uint8_t {
  hello = 1,
  measurement = 2,
  command = 3,
  heartbeat = 4,
  estop = 5,
  telemetry = 6,
  params = 7,
  ack = 8,
};
const char* to_string(MsgType t);

// One decoded frame.
struct Frame {
  std::uint8_t version = kProtocolVersion;
  MsgType type = MsgType::hello;
  std::uint16_t seq = 0;
  std::uint8_t length = 0;
  std::array<std::uint8_t, kMaxPayload> payload{};
};

// Builds the wire bytes of one frame into `out` (room for kMaxWire); returns their count, or 0
// when the payload is longer than kMaxPayload.
std::size_t encode_frame(MsgType type, std::uint16_t seq, const std::uint8_t* payload,
                         std::size_t length, std::uint8_t* out);

// What the parser threw away, and why. Each counter counts frames (runs of bytes between two
// delimiters), not bytes, except `bytes`.
struct ParserStats {
  std::uint64_t bytes = 0;         // every byte pushed
  std::uint64_t frames = 0;        // intact frames delivered
  std::uint64_t crc_errors = 0;    // well-formed COBS and length, CRC mismatch
  std::uint64_t oversize = 0;      // more than kMaxEncoded bytes before a delimiter
  std::uint64_t malformed = 0;     // bad COBS, too short, or length field not matching
  std::uint64_t bad_version = 0;   // intact frame of another protocol version
  std::uint64_t dropped_seq = 0;   // sequence numbers not (yet) delivered below the highest
  std::uint64_t reordered = 0;     // frames that came after a later one (not dropped after all)
  std::uint64_t duplicates = 0;    // late frames not missing: delivered already (or forgotten)
  std::uint64_t seq_restarts = 0;  // a sequence number going back by kSeqWindow or more
};

// Byte-at-a-time frame parser. After garbage, a corrupted byte or a lost delimiter it loses
// at most the frames the damage touched and picks up again at the next 0x00. No allocation.
class Parser {
 public:
  // A frame up to this many sequence numbers behind the highest one delivered is late
  // (reordered) or a duplicate; farther back, the peer restarted its numbering.
  static constexpr int kSeqWindow = 64;

  // Feeds one byte. Returns true when it completed an intact frame, readable through frame()
  // until the next push.
  bool push(std::uint8_t b);
  const Frame& frame() const { return frame_; }
  const ParserStats& stats() const { return stats_; }
  void clear_stats() { stats_ = {}; }
  // Forgets the last sequence number (after a HELLO or a reconnection): the next frame is not
  // compared with it.
  void reset_sequence() { have_seq_ = false; }
  // Drops a partly received frame (after the port was reopened).
  void reset() {
    n_ = 0;
    overflow_ = false;
  }

 private:
  bool finish();

  std::array<std::uint8_t, kMaxEncoded> buf_{};
  std::size_t n_ = 0;
  bool overflow_ = false;
  bool have_seq_ = false;
  std::uint16_t last_seq_ = 0;  // the highest sequence number delivered
  // Bit i: sequence number last_seq_ - i was counted in dropped_seq and has not come since.
  std::uint64_t missing_ = 0;
  Frame frame_;
  ParserStats stats_;
};

}  // namespace panservo::wire
