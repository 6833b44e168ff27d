// CRC-16/CCITT-FALSE (docs/protocol.md, "CRC"): polynomial 0x1021, initial value 0xFFFF, no
// reflection, no final XOR. Check value: crc16("123456789") = 0x29B1.
#pragma once

#include <cstddef>
#include <cstdint>

namespace panservo::wire {

// Continues a CRC over `n` more bytes; start with crc = kCrcInit.
inline constexpr std::uint16_t kCrcInit = 0xFFFF;
std::uint16_t crc16_update(std::uint16_t crc, const std::uint8_t* data, std::size_t n);
inline std::uint16_t crc16(const std::uint8_t* data, std::size_t n) {
  return crc16_update(kCrcInit, data, n);
}

}  // namespace panservo::wire
