// The ERRATA's single-joint reference simulation: a double integrator with the disturbance
// 5 + 5 sin(πt) deg/s², T = 0.01 s, a 10-bit potentiometer over 300° (0.293° steps) with
// ±0.05° noise, the sigmoid 0 → 45° over 6 s with k = 2, r1 = 70, r2 = 35 (deg/s²). The ERRATA
// reports max |e| after 2 s of 0.48° (explicit twisting, pure differentiator), 0.21° and a
// velocity-estimate error of 0.8 deg/s RMS (implicit twisting, implicit differentiator fed the
// known input), and 0.004° for the latter without the sensor.
//
// Settings that reproduce those figures, all natural: the reference acceleration fed forward
// (so C bounds only the disturbance, 10 deg/s²), L = 10 for the fed differentiator (the
// disturbance's bound: all it does not know) and L = 200 for the pure one (> r1 + r2 + C = 115,
// ERRATA), the explicit law on the measured error, the implicit law on the implicit
// differentiator's estimate. The noise differs from the ERRATA's run, so the figures are medians
// over eight noise sequences, asserted near the printed values.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "engine/control/super_twisting_differentiator.hpp"
#include "engine/control/twisting_controller.hpp"
#include "tests/support/sigmoid_move.hpp"

namespace dorsa::engine {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Scheme {
  Discretization law;
  Discretization differentiator;
  double lipschitz;
  bool known_input;
  bool law_on_estimate;
};

struct Figures {
  double max_error_deg = 0.0;
  double velocity_rms_deg_s = 0.0;
};

Figures simulate(const Scheme& scheme, bool sensor, std::uint32_t seed) {
  constexpr double T = 0.01;
  const SigmoidMove reference{0.0, 45.0, SegmentPhase(6.0, 2.0)};
  constexpr TwistingGains gains{70.0, 35.0};
  const auto law = [&](double e, double rate) {
    return scheme.law == Discretization::explicit_euler ? explicit_twisting(e, rate, gains)
                                                        : implicit_twisting(e, rate, gains, T);
  };
  const SuperTwistingDifferentiator differentiator(SuperTwistingGains::levant(scheme.lipschitz),
                                                   scheme.differentiator, T);
  std::mt19937 rng(seed);
  const double step = 300.0 / 1024.0;
  const auto measure = [&](double x) {
    if (!sensor) return x;
    const double noise = 0.05 * (2.0 * static_cast<double>(rng()) / 4294967296.0 - 1.0);
    return std::round((x + noise) / step) * step;
  };
  double x = 0.0, v = 0.0, feed = 0.0;
  SuperTwistingState estimate;
  Figures f;
  double sq = 0.0;
  int n = 0;
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * T;
    const SigmoidState r = reference.state(t);
    const double error = measure(x) - r.position;
    if (k == 0)
      estimate = SuperTwistingDifferentiator::start(error, -r.velocity);
    else
      differentiator.step(estimate, error, scheme.known_input ? feed : 0.0);
    const double e = scheme.law_on_estimate ? estimate.estimate : error;
    const double u = r.acceleration + law(e, estimate.derivative);
    feed = u - r.acceleration;  // the known input: u − h (ERRATA)
    if (t >= 2.0) {
      f.max_error_deg = std::max(f.max_error_deg, std::abs(x - r.position));
      sq += std::pow(estimate.derivative - (v - r.velocity), 2);
      ++n;
    }
    // The double integrator under u held and d(t) = 5 + 5 sin(πt), integrated exactly.
    const double c0 = std::cos(kPi * t), c1 = std::cos(kPi * (t + T));
    const double s0 = std::sin(kPi * t), s1 = std::sin(kPi * (t + T));
    x += v * T + (u + 5.0) * T * T / 2.0 + 5.0 * (T * c0 / kPi - (s1 - s0) / (kPi * kPi));
    v += (u + 5.0) * T + 5.0 * (c0 - c1) / kPi;
  }
  f.velocity_rms_deg_s = std::sqrt(sq / n);
  return f;
}

Figures median_over_seeds(const Scheme& scheme) {
  std::vector<double> errors, velocities;
  for (std::uint32_t seed = 1; seed <= 8; ++seed) {
    const Figures f = simulate(scheme, true, seed);
    errors.push_back(f.max_error_deg);
    velocities.push_back(f.velocity_rms_deg_s);
  }
  std::sort(errors.begin(), errors.end());
  std::sort(velocities.begin(), velocities.end());
  return {0.5 * (errors[3] + errors[4]), 0.5 * (velocities[3] + velocities[4])};
}

constexpr Scheme kExplicitPure{Discretization::explicit_euler, Discretization::explicit_euler,
                               200.0, false, false};
constexpr Scheme kImplicitFed{Discretization::implicit_euler, Discretization::implicit_euler, 10.0,
                              true, true};

TEST(ErrataReferenceSimulation, ExplicitTwistingWithThePureDifferentiator) {
  const Figures f = median_over_seeds(kExplicitPure);
  EXPECT_NEAR(f.max_error_deg, 0.48, 0.06);  // ERRATA: 0.48°
}

TEST(ErrataReferenceSimulation, ImplicitTwistingWithTheImplicitFedDifferentiator) {
  const Figures f = median_over_seeds(kImplicitFed);
  EXPECT_NEAR(f.max_error_deg, 0.21, 0.03);     // ERRATA: 0.21°
  EXPECT_NEAR(f.velocity_rms_deg_s, 0.8, 0.1);  // ERRATA: 0.8 deg/s RMS
  const Figures explicit_pure = median_over_seeds(kExplicitPure);
  EXPECT_LT(f.max_error_deg, 0.6 * explicit_pure.max_error_deg);
  EXPECT_LT(f.velocity_rms_deg_s, 0.3 * explicit_pure.velocity_rms_deg_s);
}

TEST(ErrataReferenceSimulation, QuantizationSetsTheFloor) {
  const Figures f = simulate(kImplicitFed, false, 1);
  // ERRATA: 0.004° without the sensor. A sliding-mode loop's worst error is sensitive to the
  // last bits of its arithmetic (0.0045–0.0051° here across harmless rewrites): the order is
  // what is asserted.
  EXPECT_GT(f.max_error_deg, 0.002);
  EXPECT_LT(f.max_error_deg, 0.006);
  // The explicit scheme's own chattering stays, sensor or not.
  EXPECT_GT(simulate(kExplicitPure, false, 1).max_error_deg, 10.0 * f.max_error_deg);
}

}  // namespace
}  // namespace dorsa::engine
