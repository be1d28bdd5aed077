// The super-twisting differentiator (Levant's robust exact differentiator) of eq. 16 / 29, with
// the signs corrected (ERRATA): with Δ = est_a − measured,
//   est_a' = est_b − l_a |Δ|^½ sign Δ,   est_b' = feed − l_b sign Δ.
// feed = 0 is the pure differentiator of eq. 29; feed = the known part of the signal's second
// derivative (the model's prediction) leaves L to bound only what the model does not know.
#pragma once

#include <cstdint>

namespace dorsa::engine {

enum class Discretization : std::uint8_t {
  explicit_euler,  ///< forward Euler, eq. 29 (the prototype's firmware)
  implicit_euler,  ///< backward Euler (Mojallizadeh et al. 2021): no numerical chattering
};

/// Differentiator gains: no defaults, they follow from the signal's Lipschitz bound (levant()).
struct SuperTwistingGains {
  double l_a;  ///< |Δ|^½ gain
  double l_b;  ///< sign gain

  /// Levant's gains for a Lipschitz bound L of the derivative (|signal'' − feed| ≤ L):
  /// l_a = 1.5 √L, l_b = 1.1 L (ERRATA, eq. 16).
  static SuperTwistingGains levant(double lipschitz_bound);
};

/// The differentiator's memory: its estimates at the last sample, and that sample's residual
/// Δ = est_a − measured (which the explicit scheme's next step needs).
struct SuperTwistingState {
  double estimate = 0.0;    ///< est_a: the filtered signal
  double derivative = 0.0;  ///< est_b: its time derivative
  double residual = 0.0;    ///< Δ at the last sample
};

/// One differentiator's settings; the state is kept apart (as MuJoCo's mjModel / mjData) so that
/// a set of joints stores its states contiguously and the settings stay immutable.
class SuperTwistingDifferentiator {
 public:
  SuperTwistingDifferentiator(SuperTwistingGains gains, Discretization scheme, double sample_s);

  /// The state that starts from a measurement with a known derivative (0 at rest): the estimate
  /// equals the measurement, so nothing jumps at the first sample.
  static SuperTwistingState start(double measured, double derivative = 0.0);

  /// Advances the state by one sample T to the new measurement. feed is the known second
  /// derivative over the sample just ended (0 for the pure differentiator).
  void step(SuperTwistingState& state, double measured, double feed) const {
    step(state, measured, feed, gains_);
  }

  /// The same with gains given for this sample (a joint whose L scales with its g_i).
  void step(SuperTwistingState& state, double measured, double feed,
            SuperTwistingGains gains) const;

  SuperTwistingGains gains() const { return gains_; }
  Discretization scheme() const { return scheme_; }
  double sample_s() const { return sample_s_; }

 private:
  SuperTwistingGains gains_;
  Discretization scheme_;
  double sample_s_;
};

}  // namespace dorsa::engine
