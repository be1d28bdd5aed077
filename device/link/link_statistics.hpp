// What a link saw, for a session's manifest and the benchmarks.
#pragma once

#include <cstdint>

#include "device/codec/frame_codec.hpp"

namespace dorsa::device {

struct LinkStatistics {
  DecoderStatistics received;  ///< the decoder's counts (frames, CRC errors, resyncs, …)
  std::uint64_t sent_frames = 0;
  std::uint64_t unsent_frames = 0;  ///< the line took too little: a frame was not sent
  std::uint64_t telemetry_frames = 0;
  std::uint64_t gaps = 0;            ///< breaks in the master's telemetry sequence
  std::uint64_t missing_frames = 0;  ///< telemetry frames the gaps add up to
  std::uint64_t retries = 0;         ///< commands sent again for want of an acknowledgement
  double longest_silence_s = 0.0;    ///< longest time without a valid telemetry frame
  /// From sending a reference to receiving the telemetry frame that answers it (reference_seq):
  /// both ways on the line, the master's jitter buffer and its tick.
  std::uint64_t round_trips = 0;
  double round_trip_p50_s = 0.0;
  double round_trip_p99_s = 0.0;
  double round_trip_max_s = 0.0;
  /// From sending a stop to the first telemetry frame that shows the master reacting (its state
  /// emergency, stopping or stopped); negative when no stop was sent or none was seen.
  double stop_reaction_s = -1.0;
};

}  // namespace dorsa::device
