// A second-order state-variable filter: from a sampled signal u, the filtered signal and its first
// two derivatives, without differentiating noise. Passing both sides of a linear regression
// (eq. 4's M Δ'' + C Δ' + K Δ = f) through the same filter keeps the relation exact while it
// removes the sensors' quantization and the straps' fast modes.
#pragma once

namespace dorsa::engine {

/// F(s) = ω²/(s² + 2ζωs + ω²), integrated by semi-implicit Euler at the tick (ωT ≪ 1).
class StateVariableFilter {
 public:
  StateVariableFilter(double cutoff_rad_s, double damping_ratio, double step_s)
      : omega_(cutoff_rad_s), zeta_(damping_ratio), step_s_(step_s) {}

  /// Starts at rest at u: a constant input is then its own output from the first sample.
  void reset(double u) { value_ = u, rate_ = 0.0, acceleration_ = 0.0; }

  void update(double u) {
    acceleration_ = omega_ * omega_ * (u - value_) - 2.0 * zeta_ * omega_ * rate_;
    rate_ += step_s_ * acceleration_;
    value_ += step_s_ * rate_;
  }

  [[nodiscard]] double value() const { return value_; }
  [[nodiscard]] double rate() const { return rate_; }                  ///< per second
  [[nodiscard]] double acceleration() const { return acceleration_; }  ///< per second²

 private:
  double omega_, zeta_, step_s_;
  double value_ = 0.0, rate_ = 0.0, acceleration_ = 0.0;
};

}  // namespace dorsa::engine
