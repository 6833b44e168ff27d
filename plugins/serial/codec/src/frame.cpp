#include "panservo/serial/frame.hpp"

#include <cstring>

#include "panservo/serial/crc.hpp"

namespace panservo::wire {

const char* to_string(MsgType t) {
  switch (t) {
    case MsgType::hello:
      return "HELLO";
    case MsgType::measurement:
      return "MEASUREMENT";
    case MsgType::command:
      return "COMMAND";
    case MsgType::heartbeat:
      return "HEARTBEAT";
    case MsgType::estop:
      return "ESTOP";
    case MsgType::telemetry:
      return "TELEMETRY";
    case MsgType::params:
      return "PARAMS";
    case MsgType::ack:
      return "ACK";
  }
  return "UNKNOWN";
}

std::size_t encode_frame(MsgType type, std::uint16_t seq, const std::uint8_t* payload,
                         std::size_t length, std::uint8_t* out) {
  if (length > kMaxPayload) return 0;
  std::uint8_t raw[kMaxRaw];
  raw[0] = kProtocolVersion;
  raw[1] = static_cast<std::uint8_t>(type);
  raw[2] = static_cast<std::uint8_t>(seq & 0xFF);
  raw[3] = static_cast<std::uint8_t>(seq >> 8);
  raw[4] = static_cast<std::uint8_t>(length);
  if (length) std::memcpy(raw + kHeaderSize, payload, length);
  const std::uint16_t crc = crc16(raw, kHeaderSize + length);
  raw[kHeaderSize + length] = static_cast<std::uint8_t>(crc & 0xFF);
  raw[kHeaderSize + length + 1] = static_cast<std::uint8_t>(crc >> 8);
  const std::size_t n = cobs_encode(raw, kHeaderSize + length + kCrcSize, out);
  out[n] = 0;
  return n + 1;
}

bool Parser::push(std::uint8_t b) {
  ++stats_.bytes;
  if (b != 0) {
    if (n_ < buf_.size())
      buf_[n_++] = b;
    else
      overflow_ = true;
    return false;
  }
  const bool ok = finish();
  n_ = 0;
  overflow_ = false;
  return ok;
}

bool Parser::finish() {
  if (overflow_) {
    ++stats_.oversize;
    return false;
  }
  if (n_ == 0) return false;  // back-to-back delimiters are allowed and mean nothing
  std::uint8_t raw[kMaxEncoded];
  const long len = cobs_decode(buf_.data(), n_, raw);
  if (len < static_cast<long>(kHeaderSize + kCrcSize) ||
      static_cast<std::size_t>(len) != kHeaderSize + raw[4] + kCrcSize) {
    ++stats_.malformed;
    return false;
  }
  const std::size_t body = static_cast<std::size_t>(len) - kCrcSize;
  const std::uint16_t crc = static_cast<std::uint16_t>(raw[body] | (raw[body + 1] << 8));
  if (crc16(raw, body) != crc) {
    ++stats_.crc_errors;
    return false;
  }
  if (raw[0] != kProtocolVersion) {
    ++stats_.bad_version;
    return false;
  }
  frame_.version = raw[0];
  frame_.type = static_cast<MsgType>(raw[1]);
  frame_.seq = static_cast<std::uint16_t>(raw[2] | (raw[3] << 8));
  frame_.length = raw[4];
  std::memcpy(frame_.payload.data(), raw + kHeaderSize, frame_.length);
  // Sequence numbers (docs/protocol.md, "Sequence numbers"): a gap counts as dropped until a
  // missing frame comes late, which makes it reordered instead.
  const std::uint16_t ahead = static_cast<std::uint16_t>(frame_.seq - last_seq_);
  const std::uint16_t behind = static_cast<std::uint16_t>(last_seq_ - frame_.seq);
  if (have_seq_ && ahead != 0 && ahead < 0x8000) {
    stats_.dropped_seq += ahead - 1u;
    // The skipped numbers last_seq_ + 1 .. seq - 1 are bits 1 .. ahead - 1.
    const std::uint64_t gap =
        ahead >= kSeqWindow ? ~std::uint64_t{1} : (std::uint64_t{1} << ahead) - 2u;
    missing_ = (ahead >= kSeqWindow ? 0 : missing_ << ahead) | gap;
    last_seq_ = frame_.seq;
  } else if (have_seq_ && behind < kSeqWindow) {
    const std::uint64_t bit = std::uint64_t{1} << behind;
    if (missing_ & bit) {
      missing_ &= ~bit;
      ++stats_.reordered;
      --stats_.dropped_seq;
    } else {
      ++stats_.duplicates;
    }
  } else {
    if (have_seq_) ++stats_.seq_restarts;
    have_seq_ = true;
    last_seq_ = frame_.seq;
    missing_ = 0;
  }
  ++stats_.frames;
  return true;
}

}  // namespace panservo::wire
