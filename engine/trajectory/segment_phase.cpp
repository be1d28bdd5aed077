#include "engine/trajectory/segment_phase.hpp"

#include <cmath>

namespace dorsa::engine {

SegmentPhase::SegmentPhase(double duration_s)
    : SegmentPhase(duration_s, sigmoid_steepness_per_s(duration_s)) {
  half_width_ = kAcosh10;  // exactly, not k·d/4 rounded twice
  tanh_half_width_ = std::tanh(half_width_ * (2.0 * duration_s - duration_s) / duration_s);
  rate_scale_ = k_ / (4.0 * tanh_half_width_);
}

SegmentPhase::SegmentPhase(double duration_s, double steepness_per_s)
    : duration_s_(duration_s),
      k_(steepness_per_s),
      half_width_(steepness_per_s * duration_s / 4.0),
      // tanh(h), taken from the very expression at(d) evaluates (y = h exactly), at run time: a
      // compile-time tanh (correctly rounded) may differ from the library's by an ulp, and
      // p(0) = 0, p(d) = 1 would no longer be exact.
      tanh_half_width_(std::tanh(half_width_ * (2.0 * duration_s - duration_s) / duration_s)),
      rate_scale_(k_ / (4.0 * tanh_half_width_)) {}

double SegmentPhase::peak_rate_per_s() const {
  return rate_scale_;
}

double SegmentPhase::peak_acceleration_per_s2() const {
  return k_ * rate_scale_ * 2.0 / (3.0 * std::sqrt(3.0));
}

}  // namespace dorsa::engine
