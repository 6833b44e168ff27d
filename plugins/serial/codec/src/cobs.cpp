#include "panservo/serial/cobs.hpp"

namespace panservo::wire {

std::size_t cobs_encode(const std::uint8_t* in, std::size_t n, std::uint8_t* out) {
  std::size_t code_at = 0, w = 1;
  std::uint8_t code = 1;
  for (std::size_t i = 0; i < n; ++i) {
    if (in[i] == 0) {
      out[code_at] = code;
      code_at = w++;
      code = 1;
      continue;
    }
    out[w++] = in[i];
    if (++code == 0xFF) {
      // A full block of 254 non-zero bytes: close it without an implied zero.
      out[code_at] = code;
      code_at = w++;
      code = 1;
    }
  }
  out[code_at] = code;
  return w;
}

long cobs_decode(const std::uint8_t* in, std::size_t n, std::uint8_t* out) {
  std::size_t r = 0, w = 0;
  while (r < n) {
    const std::uint8_t code = in[r++];
    if (code == 0) return -1;
    if (r + code - 1 > n) return -1;
    for (int i = 1; i < code; ++i) {
      if (in[r] == 0) return -1;
      out[w++] = in[r++];
    }
    // Every block but a full one (code 0xFF) and the last one stands for a zero byte.
    if (code != 0xFF && r < n) out[w++] = 0;
  }
  return static_cast<long>(w);
}

}  // namespace panservo::wire
