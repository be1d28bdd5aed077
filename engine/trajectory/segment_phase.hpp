// The normalized phase p(τ) ∈ [0, 1] that every joint of a segment follows (ERRATA,
// "Synchronization"): the corrected sigmoid of eq. 24–28 from 0 to 1, evaluated in ERRATA's
// overflow-safe tanh form, with the project's steepness k = 4·acosh(10)/d (segment_shape.hpp)
// or any other (the paper's k = 1, ERRATA's tables). A joint moving ζ0 → ζf follows
// ζ0 + (ζf − ζ0)·p(τ), which is eq. 24 with the corrected eq. 25–28 parameters.
#pragma once

#include <cmath>

#include "dsl/plan/segment_shape.hpp"

namespace dorsa::engine {

/// p and its analytic time derivatives at one instant.
struct PhaseState {
  double p = 0.0;
  double dp_dt_per_s = 0.0;
  double d2p_dt2_per_s2 = 0.0;
};

/// p(τ) = ½ + ½·tanh(y)/tanh(h), y = k(τ − d/2)/2 = h·(2τ − d)/d with h = k·d/4, the ERRATA
/// form with A = 1/(2·tanh(h)). Exactly 0 at τ = 0 and 1 at τ = d (2τ − d = ∓d is exact and so
/// is tanh(±h)/tanh(h) = ±1), monotone in between. With the project's h = acosh 10 the end
/// velocity is sech²(acosh 10) = 1 % of the peak and the end acceleration 2.6 % of its peak
/// (ERRATA item 6).
class SegmentPhase {
 public:
  /// duration_s > 0, with the project's steepness k = 4·acosh(10)/d.
  explicit SegmentPhase(double duration_s);
  /// duration_s > 0, steepness_per_s > 0.
  SegmentPhase(double duration_s, double steepness_per_s);

  /// τ = t − t_k; meant for τ in [0, d]. Outside it the sigmoid continues (p leaves [0, 1]
  /// by at most 0.25 %); ReferenceTrajectory never asks there.
  [[nodiscard]] PhaseState at(double tau_s) const {
    // y = k(τ − d/2)/2 = h·(2τ − d)/d, written so that τ = 0 and τ = d give y = ∓h exactly.
    const double y = half_width_ * (2.0 * tau_s - duration_s_) / duration_s_;
    const double tanh_y = std::tanh(y);
    const double sech2_y = 1.0 - tanh_y * tanh_y;
    // ERRATA overflow-safe eq. 24 with ζ0 = 0, ζf = 1: p = ½ + A·tanh y, ṗ = (A·k/2)·sech²y,
    // p̈ = −(A·k²/2)·sech²y·tanh y, A = 1/(2·tanh h).
    const double rate = rate_scale_ * sech2_y;
    return {0.5 + 0.5 * (tanh_y / tanh_half_width_), rate, -k_ * rate * tanh_y};
  }

  /// ṗ at mid-segment, its largest value: k / (4·tanh h) (≈ 3.01 / d for the project's k).
  [[nodiscard]] double peak_rate_per_s() const;

  /// p̈ at its extremes, τ where tanh y = ∓1/√3: k²/(4·tanh h)·2/(3√3).
  [[nodiscard]] double peak_acceleration_per_s2() const;

  [[nodiscard]] double duration_s() const { return duration_s_; }
  [[nodiscard]] double steepness_per_s() const { return k_; }

 private:
  double duration_s_;
  double k_;
  double half_width_;       ///< h = k·d/4
  double tanh_half_width_;  ///< tanh(k·d/4)
  double rate_scale_;       ///< k / (4·tanh(acosh 10)) = peak ṗ
};

}  // namespace dorsa::engine
