#include "device/codec/cobs.hpp"

namespace dorsa::device {

std::optional<std::size_t> cobs_encode(std::span<const std::uint8_t> in,
                                       std::span<std::uint8_t> out) {
  if (out.size() < cobs_max_encoded_size(in.size())) return std::nullopt;
  std::size_t code_at = 0;  // where the current block's code byte goes
  std::size_t write = 1;
  std::uint8_t code = 1;
  for (const std::uint8_t byte : in) {
    if (byte == 0) {
      out[code_at] = code;
      code_at = write++;
      code = 1;
      continue;
    }
    out[write++] = byte;
    if (++code == 0xFF) {  // a full block of 254 non-zero bytes: no implied zero after it
      out[code_at] = code;
      code_at = write++;
      code = 1;
    }
  }
  out[code_at] = code;
  return write;
}

std::optional<std::size_t> cobs_decode(std::span<const std::uint8_t> in,
                                       std::span<std::uint8_t> out) {
  std::size_t read = 0;
  std::size_t write = 0;
  while (read < in.size()) {
    const std::uint8_t code = in[read++];
    if (code == 0) return std::nullopt;
    const std::size_t block = code - 1U;
    if (block > in.size() - read || block > out.size() - write) return std::nullopt;
    for (std::size_t i = 0; i < block; ++i) {
      if (in[read] == 0) return std::nullopt;
      out[write++] = in[read++];
    }
    // A block shorter than 254 bytes stands for a zero after it, except at the very end.
    if (code != 0xFF && read < in.size()) {
      if (write >= out.size()) return std::nullopt;
      out[write++] = 0;
    }
  }
  return write;
}

}  // namespace dorsa::device
