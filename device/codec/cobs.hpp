// Consistent Overhead Byte Stuffing (Cheshire & Baker 1999): a frame's bytes re-coded without any
// zero, so that a zero byte marks every frame's end and a receiver that joins mid-stream or loses
// bytes resynchronises at the next zero. Overhead: one byte per 254, i.e. one for our frames
// (SLIP's escaping can double a frame's size in the worst case; COBS's worst case is fixed).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

namespace dorsa::device {

/// The largest encoding of n bytes (without the zero delimiter).
constexpr std::size_t cobs_max_encoded_size(std::size_t n) {
  return n + n / 254 + 1;
}

/// Encodes `in` into `out` (at least cobs_max_encoded_size(in.size()) bytes); returns the length
/// written, or nothing when `out` is too small. No zero is written.
std::optional<std::size_t> cobs_encode(std::span<const std::uint8_t> in,
                                       std::span<std::uint8_t> out);

/// Decodes one frame's bytes (without its delimiter) into `out`; nothing when the input is not a
/// valid COBS encoding (a zero inside, a code running past the end) or `out` is too small.
/// Never reads past `in` nor writes past `out`.
std::optional<std::size_t> cobs_decode(std::span<const std::uint8_t> in,
                                       std::span<std::uint8_t> out);

}  // namespace dorsa::device
