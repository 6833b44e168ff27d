#include "panservo/serial/crc.hpp"

namespace panservo::wire {

std::uint16_t crc16_update(std::uint16_t crc, const std::uint8_t* data, std::size_t n) {
  // Bitwise, most significant bit first: small enough for any firmware, fast enough for
  // frames of under a hundred bytes.
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<std::uint16_t>(crc ^ (static_cast<std::uint16_t>(data[i]) << 8));
    for (int b = 0; b < 8; ++b)
      crc = (crc & 0x8000) ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021)
                           : static_cast<std::uint16_t>(crc << 1);
  }
  return crc;
}

}  // namespace panservo::wire
