// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor; check value 0x29B1
// for "123456789"), the CRC of MAVLink's X.25 cousin that a PIC18 computes from a 512-byte table
// or bit by bit. Written here because it is ten lines and Boost.CRC's templated engine would pull
// a heavyweight header into the firmware-shaped codec for no gain.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace dorsa::device {

namespace detail {
constexpr std::array<std::uint16_t, 256> make_crc16_table() {
  std::array<std::uint16_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    auto crc = static_cast<std::uint16_t>(i << 8);
    for (int bit = 0; bit < 8; ++bit)
      crc = static_cast<std::uint16_t>((crc & 0x8000U) ? (crc << 1) ^ 0x1021U : crc << 1);
    table[i] = crc;
  }
  return table;
}
inline constexpr std::array<std::uint16_t, 256> kCrc16Table = make_crc16_table();
}  // namespace detail

inline constexpr std::uint16_t kCrc16Initial = 0xFFFF;

/// Continues a CRC over `bytes`.
constexpr std::uint16_t crc16_update(std::uint16_t crc, std::span<const std::uint8_t> bytes) {
  for (const std::uint8_t b : bytes)
    crc = static_cast<std::uint16_t>((crc << 8) ^ detail::kCrc16Table[((crc >> 8) ^ b) & 0xFFU]);
  return crc;
}

constexpr std::uint16_t crc16_update(std::uint16_t crc, std::uint8_t byte) {
  return static_cast<std::uint16_t>((crc << 8) ^ detail::kCrc16Table[((crc >> 8) ^ byte) & 0xFFU]);
}

}  // namespace dorsa::device
