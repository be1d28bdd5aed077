// The twisting controller of eq. 11 / 30 in its usual form (ERRATA): the paper's negative gains
// k̄_1, k̄_2 of eq. 12 are −r1, −r2, and the law is u = −r1 sign(e) − r2 sign(ė). u is the
// commanded second derivative of the error e (in e's units per s²).
#pragma once

namespace dorsa::engine {

/// Sufficient conditions for finite-time convergence with a disturbance bounded by C
/// (the disturbance plus the reference acceleration the law has to cover):
/// r1 > r2 > 0, r2 > C, r1 − r2 > C.
struct TwistingGains {
  double r1;  ///< gain on sign(e)
  double r2;  ///< gain on sign(ė)
};

/// Explicit twisting: u = −r1 sign(e) − r2 sign(ė), sign(0) = 0.
double explicit_twisting(double error, double error_rate, TwistingGains gains);

/// Implicit twisting (Huber, Acary & Brogliato, CDC 2014; the ERRATA's form): the u, held over
/// the next sample T, that solves 0 ∈ u + r1 Sgn(e + T ė + T² u/2) + r2 Sgn(ė + T u), the signs
/// taken of the error and its rate at the end of the sample, predicted exactly for a double
/// integrator under a held u. The right side is strictly increasing in u, so the solution exists
/// and is unique; |u| ≤ r1 + r2. On a noise-free double integrator the error reaches 0 exactly,
/// though a velocity may keep alternating (e = 0, ė = ±v, u = ∓2v/T): a neutral two-cycle of
/// the inclusion that the plant's damping ends.
double implicit_twisting(double error, double error_rate, TwistingGains gains, double sample_s);

}  // namespace dorsa::engine
