// The bounds the therapy language enforces, beyond the clinical and ISO ones of dsl/plan/.
// Documented in docs/dsl.md.
#pragma once

#include <cstddef>

#include "dsl/plan/control_period.hpp"

namespace dorsa::dsl {

/// Larger files are refused before reading (a script of 10,000 lines is ~250 KiB).
inline constexpr std::size_t kMaxScriptBytes = 16u << 20;

/// Blocks inside blocks: deeper is refused before parsing (the parser is recursive descent).
inline constexpr std::size_t kMaxNestingDepth = 32;

/// One control tick of the engine (T, dsl/plan/control_period.hpp): no segment can be shorter.
inline constexpr double kControlTick_s = kControlPeriod_s;
/// Longest movement or hold.
inline constexpr double kMaxSegmentDuration_s = 600.0;
/// A hold longer than this is legal but suspicious (warning).
inline constexpr double kLongHold_s = 120.0;

/// Repeat and warm-up counts.
inline constexpr double kMinCount = 1;
inline constexpr double kMaxCount = 100;

/// Longest therapy, and most segments once repeats and warm-ups are unrolled.
inline constexpr double kMaxTherapyDuration_s = 2.0 * 3600.0;
inline constexpr std::size_t kMaxSegments = 100'000;

/// Highest speed limit a script or profile may set: the orthosis mobilises slowly (the paper's
/// trajectories move a few degrees per second); faster motion is outside what it is built for.
inline constexpr double kMaxSpeedLimit_deg_s = 30.0;

}  // namespace dorsa::dsl
