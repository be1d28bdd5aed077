// Frames on the wire (docs/protocol.md): COBS(len, type, seq, payload, crc16) then a zero byte.
// len is the payload's length; the CRC-16/CCITT-FALSE covers len, type, seq and payload, then the
// type's seed (message_type.hpp); it is sent little-endian. Fixed buffers, no allocation: the
// same code could be the firmware's.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "device/codec/cobs.hpp"
#include "device/codec/message_type.hpp"

namespace dorsa::device {

inline constexpr std::size_t kMaxPayloadBytes = 96;
inline constexpr std::size_t kFrameHeaderBytes = 3;  ///< len, type, seq
inline constexpr std::size_t kFrameCrcBytes = 2;
inline constexpr std::size_t kMaxRawFrameBytes =
    kFrameHeaderBytes + kMaxPayloadBytes + kFrameCrcBytes;
/// Longest frame on the wire, with its zero delimiter.
inline constexpr std::size_t kMaxWireFrameBytes = cobs_max_encoded_size(kMaxRawFrameBytes) + 1;

/// Wire size of a frame with `payload_bytes` (COBS adds one byte below 254, plus the zero).
constexpr std::size_t wire_frame_bytes(std::size_t payload_bytes) {
  return cobs_max_encoded_size(kFrameHeaderBytes + payload_bytes + kFrameCrcBytes) + 1;
}

/// One decoded frame. `payload` is valid up to `length`.
struct Frame {
  MessageType type = MessageType::heartbeat;
  std::uint8_t sequence = 0;
  std::uint8_t length = 0;
  std::array<std::uint8_t, kMaxPayloadBytes> payload{};

  std::span<const std::uint8_t> bytes() const { return {payload.data(), length}; }
};

using WireFrame = std::array<std::uint8_t, kMaxWireFrameBytes>;

/// Encodes a frame with its delimiter into `out`; returns the bytes used (0 when the payload's
/// length does not match its type's layout: a programming error the tests catch).
std::size_t encode_frame(const Frame& frame, WireFrame& out);

/// What a decoder has seen, for the link statistics of a session's manifest.
struct DecoderStatistics {
  std::uint64_t bytes = 0;
  std::uint64_t frames = 0;           ///< valid frames
  std::uint64_t crc_errors = 0;       ///< well-framed, but the CRC did not match
  std::uint64_t malformed = 0;        ///< bad COBS, a length that disagrees, an unknown type
  std::uint64_t oversized = 0;        ///< no delimiter within the longest frame: dropped
  std::uint64_t resyncs = 0;          ///< times bytes were thrown away up to the next delimiter
  std::uint64_t discarded_bytes = 0;  ///< bytes thrown away (garbage, corrupt frames)
};

/// Decodes a byte stream into frames. A frame ends at a zero byte; anything between two zeros
/// that is not a valid frame is counted and skipped, so the decoder resynchronises after garbage
/// by construction. It never holds more than the longest frame: a run of bytes without a zero is
/// dropped (and counted) once it exceeds that.
class FrameDecoder {
 public:
  /// Feeds one byte; true when it completed a valid frame, then available in frame().
  bool push(std::uint8_t byte);

  const Frame& frame() const { return frame_; }
  const DecoderStatistics& statistics() const { return statistics_; }

 private:
  bool finish();
  void discard();

  std::array<std::uint8_t, cobs_max_encoded_size(kMaxRawFrameBytes)> pending_{};
  std::size_t pending_bytes_ = 0;
  bool overflowing_ = false;
  Frame frame_;
  DecoderStatistics statistics_;
};

}  // namespace dorsa::device
