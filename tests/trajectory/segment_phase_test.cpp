// The normalized phase with the project's steepness k = 4·acosh(10)/d (segment_shape.hpp).
#include "engine/trajectory/segment_phase.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dsl/language_limits.hpp"
#include "dsl/plan/segment_shape.hpp"

namespace dorsa::engine {
namespace {

/// Durations of the language's whole range, one tick (0.01 s) to 10 min in hundredths, with the
/// ends as often as everything in between: the shortest is where rounding bites.
rc::Gen<double> durations() {
  return rc::gen::oneOf(
      rc::gen::element(dsl::kControlTick_s, 2.0 * dsl::kControlTick_s, dsl::kMaxSegmentDuration_s),
      rc::gen::map(rc::gen::inRange(1, 60001), [](int hundredths) { return hundredths / 100.0; }));
}

RC_GTEST_PROP(SegmentPhaseProperty, EndpointsAndMidpointAreExact, ()) {
  const double d = *durations();
  const SegmentPhase phase(d);
  RC_ASSERT(phase.at(0.0).p == 0.0);
  RC_ASSERT(phase.at(d).p == 1.0);
  RC_ASSERT(phase.at(d / 2.0).p == 0.5);
}

RC_GTEST_PROP(SegmentPhaseProperty, IsMonotoneWithinZeroAndOne, ()) {
  const double d = *durations();
  const SegmentPhase phase(d);
  double previous = 0.0;
  for (int i = 0; i <= 2000; ++i) {
    const PhaseState s = phase.at(d * i / 2000.0);
    RC_ASSERT(s.p >= previous);
    RC_ASSERT(s.p <= 1.0);
    RC_ASSERT(s.dp_dt_per_s > 0.0);
    previous = s.p;
  }
}

RC_GTEST_PROP(SegmentPhaseProperty, EndVelocityIsOnePercentOfThePeak, ()) {
  const double d = *durations();
  const SegmentPhase phase(d);
  const double peak = phase.at(d / 2.0).dp_dt_per_s;
  RC_ASSERT(peak == phase.peak_rate_per_s());
  // sech²(acosh 10) = 1/100: "below 1 %" holds with equality at k·d = 4·acosh(10), to rounding.
  RC_ASSERT(std::abs(phase.at(0.0).dp_dt_per_s / peak - 0.01) <= 1e-13);
  RC_ASSERT(std::abs(phase.at(d).dp_dt_per_s / peak - 0.01) <= 1e-13);
  // ERRATA item 6: the end acceleration is 2.6 % of its peak.
  const double end_acceleration = std::abs(phase.at(d).d2p_dt2_per_s2);
  RC_ASSERT(std::abs(end_acceleration / phase.peak_acceleration_per_s2() - 0.02585) <= 5e-5);
}

RC_GTEST_PROP(SegmentPhaseProperty, PeakSpeedIsTheCheckersSigmoidPeakSpeed, ()) {
  // The checker bounds speeds with sigmoid_peak_speed(); the engine must move exactly that fast.
  const double d = *durations();
  const double delta = *rc::gen::inRange(-950, 951) / 10.0;
  const SegmentPhase phase(d);
  const double analytic = std::abs(delta) * phase.at(d / 2.0).dp_dt_per_s;
  RC_ASSERT(std::abs(analytic - sigmoid_peak_speed(delta, d)) <= 1e-13 * (1.0 + analytic));
  RC_ASSERT(std::abs(analytic * d - 3.0083 * std::abs(delta)) <= 1e-4 * std::abs(delta));
}

RC_GTEST_PROP(SegmentPhaseProperty, DerivativesMatchFiniteDifferences, ()) {
  const double d = *durations();
  const SegmentPhase phase(d);
  const double tau = d * *rc::gen::inRange(1, 1000) / 1000.0;
  const double h = d * 1e-4;
  const double fd_rate = (phase.at(tau + h).p - phase.at(tau - h).p) / (2.0 * h);
  const double fd_acceleration =
      (phase.at(tau + h).dp_dt_per_s - phase.at(tau - h).dp_dt_per_s) / (2.0 * h);
  const PhaseState s = phase.at(tau);
  RC_ASSERT(std::abs(fd_rate - s.dp_dt_per_s) <= 1e-6 * phase.peak_rate_per_s());
  RC_ASSERT(std::abs(fd_acceleration - s.d2p_dt2_per_s2) <=
            1e-6 * phase.peak_acceleration_per_s2());
}

TEST(SegmentPhase, SteepnessTimesDurationIsFourAcosh10) {
  EXPECT_DOUBLE_EQ(SegmentPhase(8.0).steepness_per_s() * 8.0, 4.0 * std::acosh(10.0));
  EXPECT_DOUBLE_EQ(kAcosh10, std::acosh(10.0));
}

}  // namespace
}  // namespace dorsa::engine
