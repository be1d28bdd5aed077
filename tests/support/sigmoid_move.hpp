// One joint's sigmoid move ζ0 → ζf as the engine evaluates it, ζ0 + (ζf − ζ0)·p(τ) with
// SegmentPhase's p (eq. 24–28 corrected), for tests that drive a single joint without a plan.
#pragma once

#include "engine/trajectory/segment_phase.hpp"

namespace dorsa::engine {

/// Position, velocity and acceleration at one instant, in the units of ζ (per s, per s²).
struct SigmoidState {
  double position = 0.0;
  double velocity = 0.0;
  double acceleration = 0.0;
};

struct SigmoidMove {
  double zeta0 = 0.0;
  double zetaf = 0.0;
  SegmentPhase phase;

  [[nodiscard]] SigmoidState state(double tau_s) const {
    const PhaseState p = phase.at(tau_s);
    const double delta = zetaf - zeta0;
    return {zeta0 + delta * p.p, delta * p.dp_dt_per_s, delta * p.d2p_dt2_per_s2};
  }
};

}  // namespace dorsa::engine
