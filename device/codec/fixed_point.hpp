// Fixed-point quantities on the wire: the PIC18 has no FPU, so every value is an integer count
// of a stated unit, little-endian (docs/protocol.md, "Units"). Encoding saturates and says so.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace dorsa::device {

inline constexpr double kAngleLsb_deg = 0.005;       ///< i16: ±163.8°, every joint's range fits
inline constexpr double kVelocityLsb_deg_s = 0.002;  ///< i16: ±65.5 °/s
inline constexpr double kForceLsb_N = 0.01;          ///< i16: ±327 N, above every ISO ceiling
inline constexpr double kLimitLsb_deg = 0.01;        ///< i16 joint limits
inline constexpr double kGainLsb = 1e-6;             ///< i32 gains: 6 decimals, ±2147

/// value / lsb rounded to the nearest count, clamped to T's range; `saturated` set when clamped
/// (a NaN counts as saturated and encodes as 0).
template <class T>
inline T to_counts(double value, double lsb, bool& saturated) {
  const double counts = value / lsb;
  if (!(counts == counts)) {
    saturated = true;
    return 0;
  }
  constexpr double lo = static_cast<double>(std::numeric_limits<T>::min());
  constexpr double hi = static_cast<double>(std::numeric_limits<T>::max());
  if (counts < lo) {
    saturated = true;
    return std::numeric_limits<T>::min();
  }
  if (counts > hi) {
    saturated = true;
    return std::numeric_limits<T>::max();
  }
  return static_cast<T>(std::lround(counts));
}

template <class T>
inline double from_counts(T counts, double lsb) {
  return static_cast<double>(counts) * lsb;
}

}  // namespace dorsa::device
