// Consistent Overhead Byte Stuffing (docs/protocol.md, "COBS"): turns a block with zero bytes
// into one without, so that a single 0x00 can delimit frames on the wire.
#pragma once

#include <cstddef>
#include <cstdint>

namespace panservo::wire {

// Worst-case encoded size of n bytes: one code byte per started block of 254, plus one.
constexpr std::size_t cobs_max_encoded(std::size_t n) {
  return n + n / 254 + 1;
}

// Encodes `n` bytes of `in` into `out` (room for cobs_max_encoded(n)); returns the encoded
// length. The result contains no zero byte; the delimiter is not written.
std::size_t cobs_encode(const std::uint8_t* in, std::size_t n, std::uint8_t* out);

// Decodes `n` encoded bytes (no delimiter) into `out` (room for n bytes). Returns the decoded
// length, or -1 when the input is not valid COBS (a zero byte, or a code running past the end).
long cobs_decode(const std::uint8_t* in, std::size_t n, std::uint8_t* out);

}  // namespace panservo::wire
