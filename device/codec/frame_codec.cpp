#include "device/codec/frame_codec.hpp"

namespace dorsa::device {
namespace {

std::uint16_t frame_crc(std::span<const std::uint8_t> covered, std::uint8_t seed) {
  return crc16_update(crc16_update(kCrc16Initial, covered), seed);
}

}  // namespace

std::size_t encode_frame(const Frame& frame, WireFrame& out) {
  const MessageLayout* layout = message_layout(static_cast<std::uint8_t>(frame.type));
  if (layout == nullptr || layout->payload_bytes != frame.length) return 0;
  std::array<std::uint8_t, kMaxRawFrameBytes> raw{};
  raw[0] = frame.length;
  raw[1] = static_cast<std::uint8_t>(frame.type);
  raw[2] = frame.sequence;
  for (std::size_t i = 0; i < frame.length; ++i)
    raw[kFrameHeaderBytes + i] = frame.payload[i];
  const std::size_t covered = kFrameHeaderBytes + frame.length;
  const std::uint16_t crc = frame_crc({raw.data(), covered}, message_seed(*layout));
  raw[covered] = static_cast<std::uint8_t>(crc & 0xFFU);
  raw[covered + 1] = static_cast<std::uint8_t>(crc >> 8);
  const std::optional<std::size_t> n =
      cobs_encode({raw.data(), covered + kFrameCrcBytes}, {out.data(), out.size() - 1});
  if (!n) return 0;
  out[*n] = 0;
  return *n + 1;
}

bool FrameDecoder::push(std::uint8_t byte) {
  ++statistics_.bytes;
  if (byte != 0) {
    if (pending_bytes_ < pending_.size()) {
      pending_[pending_bytes_++] = byte;
    } else {
      if (!overflowing_) {
        ++statistics_.oversized;
        ++statistics_.resyncs;
        statistics_.discarded_bytes += pending_bytes_;
      }
      overflowing_ = true;
      ++statistics_.discarded_bytes;
    }
    return false;
  }
  if (overflowing_) {  // the end of an overlong run: start afresh after this zero
    overflowing_ = false;
    pending_bytes_ = 0;
    return false;
  }
  if (pending_bytes_ == 0) return false;  // back-to-back delimiters are idle line, not errors
  const bool ok = finish();
  pending_bytes_ = 0;
  return ok;
}

bool FrameDecoder::finish() {
  std::array<std::uint8_t, kMaxRawFrameBytes> raw{};
  const std::optional<std::size_t> n = cobs_decode({pending_.data(), pending_bytes_}, raw);
  if (!n || *n < kFrameHeaderBytes + kFrameCrcBytes) {
    ++statistics_.malformed;
    discard();
    return false;
  }
  const std::uint8_t length = raw[0];
  const MessageLayout* layout = message_layout(raw[1]);
  if (layout == nullptr || layout->payload_bytes != length ||
      *n != kFrameHeaderBytes + length + kFrameCrcBytes) {
    ++statistics_.malformed;
    discard();
    return false;
  }
  const std::size_t covered = kFrameHeaderBytes + length;
  const auto sent = static_cast<std::uint16_t>(raw[covered] | (raw[covered + 1] << 8));
  if (frame_crc({raw.data(), covered}, message_seed(*layout)) != sent) {
    ++statistics_.crc_errors;
    discard();
    return false;
  }
  frame_.type = layout->type;
  frame_.sequence = raw[2];
  frame_.length = length;
  for (std::size_t i = 0; i < length; ++i)
    frame_.payload[i] = raw[kFrameHeaderBytes + i];
  ++statistics_.frames;
  return true;
}

void FrameDecoder::discard() {
  ++statistics_.resyncs;
  statistics_.discarded_bytes += pending_bytes_ + 1;  // with its delimiter
}

}  // namespace dorsa::device
