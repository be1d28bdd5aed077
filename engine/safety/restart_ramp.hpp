// A restart after a stop moves from where the orthosis IS (the measured posture) to where the
// halted plan's reference is, along a minimum-jerk blend: the reference never jumps to where
// the plan had got to (the failure of ros2_control issue #674), and it starts and ends at rest.
#pragma once

#include <algorithm>

#include "dsl/plan/joints.hpp"

namespace dorsa::engine {

class RestartRamp {
 public:
  /// From `measured_deg` to `target_deg` over duration_s (> 0).
  void begin(const JointVector& measured_deg, const JointVector& target_deg, double duration_s) {
    from_deg_ = measured_deg;
    to_deg_ = target_deg;
    duration_s_ = duration_s > 0.0 ? duration_s : 1e-9;
  }

  /// Position, velocity and acceleration `elapsed_s` into the ramp: s(u) = 10u³ − 15u⁴ + 6u⁵.
  /// (The loop runs the ramp on a clock of its own, so that a stop during a restart slows it
  /// along its path like any other movement.)
  void sample(double elapsed_s, JointVector& position_deg, JointVector& velocity_deg_s,
              JointVector& acceleration_deg_s2) const {
    const double u = std::clamp(elapsed_s / duration_s_, 0.0, 1.0);
    const double s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
    const double ds = 30.0 * u * u * (1.0 - u) * (1.0 - u) / duration_s_;
    const double dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (duration_s_ * duration_s_);
    position_deg = from_deg_ + s * (to_deg_ - from_deg_);
    velocity_deg_s = ds * (to_deg_ - from_deg_);
    acceleration_deg_s2 = dds * (to_deg_ - from_deg_);
  }

  [[nodiscard]] bool done(double elapsed_s) const { return elapsed_s >= duration_s_ - 1e-12; }
  [[nodiscard]] double duration_s() const { return duration_s_; }

 private:
  JointVector from_deg_ = JointVector::Zero();
  JointVector to_deg_ = JointVector::Zero();
  double duration_s_ = 1.0;
};

}  // namespace dorsa::engine
