// The synchronized references of whole plans (issue 2, "Synchronized sigmoid references").
#include "engine/trajectory/reference_trajectory.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dsl/plan/segment_shape.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"
#include "tests/trajectory/pad_keeping_map.hpp"
#include "tests/trajectory/plan_builder.hpp"

namespace dorsa::engine {
namespace {

using test::flexion;
using test::PlanBuilder;

const LinearKinematicMap& shipped_map() {
  static const LinearKinematicMap map = [] {
    auto result = load_linear_kinematic_map(std::filesystem::path(DORSA_SOURCE_DIR) / "models" /
                                            kKinematicMapFileName);
    if (!result.ok()) throw std::runtime_error(result.diagnostics.at(0).message);
    return *result.value;
  }();
  return map;
}

ReferenceTrajectory build(const Plan& plan, const KinematicMap& map = shipped_map()) {
  Result<ReferenceTrajectory> result = ReferenceTrajectory::build(plan, map);
  if (!result.ok()) throw std::runtime_error(result.diagnostics.at(0).message);
  return std::move(*result.value);
}

/// Random plans as the language makes them: movements to postures within the clinical maxima
/// (0.5 deg steps, 1.5…30.5 s) and holds (the language's shortest, one tick of 0.01 s, and 0.02 s,
/// then 2…30.5 s), starting at neutral. (Movements that short need tiny amplitudes under the
/// speed limits; the derivatives' finite differences below are sized for seconds-long ones.)
rc::Gen<Plan> plans() {
  const auto step =
      rc::gen::tuple(rc::gen::inRange(0, 4), rc::gen::inRange(-70, 121), rc::gen::inRange(-40, 41),
                     rc::gen::inRange(-36, 37), rc::gen::inRange(2, 61));
  return rc::gen::map(
      rc::gen::resize(
          12, rc::gen::nonEmpty(rc::gen::container<std::vector<decltype(step)::ValueType>>(step))),
      [](const auto& steps) {
        PlanBuilder builder;
        for (const auto& [kind, f, s, r, half_seconds] : steps) {
          if (kind == 0)
            builder.hold(half_seconds == 2   ? 0.01
                         : half_seconds == 3 ? 0.02
                                             : half_seconds / 2.0 + 0.5);
          else
            builder.move_to({f / 2.0, s / 2.0, r / 2.0}, half_seconds / 2.0 + 0.5);
        }
        return builder.plan();
      });
}

// --- synchronization ---------------------------------------------------------------------------

RC_GTEST_PROP(ReferenceTrajectoryProperty, EveryJointIsAtRestAtEverySegmentBoundary, ()) {
  const Plan plan = *plans();
  const ReferenceTrajectory reference = build(plan);
  for (std::size_t i = 0; i < plan.segments.size(); ++i) {
    const Segment& segment = plan.segments[i];
    if (segment.kind != SegmentKind::movement) continue;
    const SegmentPhase phase(segment.duration_s);
    const JointVector peak_speed = reference.segment_peak_speed_deg_s(i);
    const JointVector delta = reference.segment_end_deg(i) - reference.segment_start_deg(i);
    const JointVector peak_acceleration = delta.cwiseAbs() * phase.peak_acceleration_per_s2();
    for (const double t : {segment.start_s, segment.end_s() - 1e-9}) {
      const ReferenceSample s = reference.at(t);
      RC_ASSERT(s.segment == i);
      for (Eigen::Index j = 0; j < 23; ++j) {
        RC_ASSERT(std::abs(s.velocity_deg_s[j]) <= 0.0101 * peak_speed[j] + 1e-12);
        RC_ASSERT(std::abs(s.acceleration_deg_s2[j]) <= 0.026 * peak_acceleration[j] + 1e-9);
      }
    }
  }
}

RC_GTEST_PROP(ReferenceTrajectoryProperty, AllJointsStartAndArriveTogether, ()) {
  // In a movement every joint (and every trunk axis) has covered the same fraction p of its way.
  const Plan plan = *plans();
  const ReferenceTrajectory reference = build(plan);
  for (std::size_t i = 0; i < plan.segments.size(); ++i) {
    const Segment& segment = plan.segments[i];
    if (segment.kind != SegmentKind::movement) continue;
    const JointVector start = reference.segment_start_deg(i);
    const JointVector delta = reference.segment_end_deg(i) - start;
    for (int k = 0; k <= 20; ++k) {
      const double tau = segment.duration_s * k / 20.0 * (1.0 - 1e-12);
      const ReferenceSample s = reference.at(segment.start_s + tau);
      RC_ASSERT(s.phase == SegmentPhase(segment.duration_s).at(tau).p);
      for (Eigen::Index j = 0; j < 23; ++j)
        if (std::abs(delta[j]) > 1e-6)
          RC_ASSERT(std::abs((s.position_deg[j] - start[j]) / delta[j] - s.phase) <= 1e-12);
      for (TrunkAxis axis : kTrunkAxes) {
        const double axis_delta = segment.to[axis] - segment.from[axis];
        RC_ASSERT(std::abs(s.posture[axis] - (segment.from[axis] + axis_delta * s.phase)) <= 1e-12);
      }
    }
  }
}

RC_GTEST_PROP(ReferenceTrajectoryProperty, JointsMoveOnlyInsideMovementsAndHoldsAreExact, ()) {
  const Plan plan = *plans();
  const ReferenceTrajectory reference = build(plan);
  const ReferenceSample before = reference.at(-1.0);
  RC_ASSERT(!before.segment.has_value());
  RC_ASSERT(before.position_deg == shipped_map().joints_deg(kNeutral));
  RC_ASSERT(before.velocity_deg_s.isZero(0.0) && before.acceleration_deg_s2.isZero(0.0));
  for (const double t : {plan.duration_s(), plan.duration_s() + 100.0}) {
    const ReferenceSample after = reference.at(t);
    RC_ASSERT(!after.segment.has_value());
    RC_ASSERT(after.posture == plan.final_posture());
    RC_ASSERT(after.position_deg == shipped_map().joints_deg(plan.final_posture()));
    RC_ASSERT(after.velocity_deg_s.isZero(0.0) && after.acceleration_deg_s2.isZero(0.0));
  }
  for (std::size_t i = 0; i < plan.segments.size(); ++i) {
    const Segment& segment = plan.segments[i];
    if (segment.kind != SegmentKind::hold) continue;
    for (int k = 0; k < 10; ++k) {
      const ReferenceSample s = reference.at(segment.start_s + segment.duration_s * k / 10.0);
      RC_ASSERT(s.segment == i);
      RC_ASSERT(s.position_deg == reference.segment_start_deg(i));
      RC_ASSERT(s.posture == segment.from);
      RC_ASSERT(s.velocity_deg_s.isZero(0.0) && s.acceleration_deg_s2.isZero(0.0));
    }
  }
}

RC_GTEST_PROP(ReferenceTrajectoryProperty, PositionIsContinuousAcrossBoundaries, ()) {
  const Plan plan = *plans();
  const ReferenceTrajectory reference = build(plan);
  for (const Segment& segment : plan.segments) {
    const JointVector left = reference.at(segment.end_s() - 1e-9).position_deg;
    const JointVector right = reference.at(segment.end_s()).position_deg;
    RC_ASSERT((left - right).cwiseAbs().maxCoeff() <= 1e-6);
  }
}

RC_GTEST_PROP(ReferenceTrajectoryProperty, JointsAreTheMapOfTheReferencePosture, ()) {
  // θ(t) = Q(posture(t)) at every instant: the references are a function of the posture alone.
  const Plan plan = *plans();
  const ReferenceTrajectory reference = build(plan);
  for (double t = -0.5; t <= plan.duration_s() + 0.5; t += 0.37) {
    const ReferenceSample s = reference.at(t);
    RC_ASSERT((s.position_deg - shipped_map().joints_deg(s.posture)).cwiseAbs().maxCoeff() <= 1e-9);
  }
}

RC_GTEST_PROP(ReferenceTrajectoryProperty, VelocityAndAccelerationAreTheDerivatives, ()) {
  const Plan plan = *plans();
  const ReferenceTrajectory reference = build(plan);
  const double h = 1e-4;
  for (const Segment& segment : plan.segments) {
    for (int k = 1; k < 10; ++k) {
      const double t = segment.start_s + segment.duration_s * k / 10.0;
      const ReferenceSample s = reference.at(t), plus = reference.at(t + h),
                            minus = reference.at(t - h);
      const JointVector fd_velocity = (plus.position_deg - minus.position_deg) / (2.0 * h);
      const JointVector fd_acceleration = (plus.velocity_deg_s - minus.velocity_deg_s) / (2.0 * h);
      RC_ASSERT((fd_velocity - s.velocity_deg_s).cwiseAbs().maxCoeff() <= 1e-5);
      RC_ASSERT((fd_acceleration - s.acceleration_deg_s2).cwiseAbs().maxCoeff() <= 1e-4);
      for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
        const double fd = (plus.posture[kTrunkAxes[a]] - minus.posture[kTrunkAxes[a]]) / (2.0 * h);
        RC_ASSERT(std::abs(fd - s.posture_rate_deg_s[a]) <= 1e-5);
      }
    }
  }
}

RC_GTEST_PROP(ReferenceTrajectoryProperty, CursorGivesExactlyWhatRandomAccessGives, ()) {
  const Plan plan = *plans();
  const ReferenceTrajectory reference = build(plan);
  const auto same = [](const ReferenceSample& a, const ReferenceSample& b) {
    return a.segment == b.segment && a.phase == b.phase && a.posture == b.posture &&
           a.position_deg == b.position_deg && a.velocity_deg_s == b.velocity_deg_s &&
           a.acceleration_deg_s2 == b.acceleration_deg_s2;
  };
  ReferenceCursor cursor;
  const auto ticks = static_cast<long>(std::ceil(plan.duration_s() / 0.01)) + 100;
  for (long k = -10; k <= ticks; ++k) {  // the 100 Hz loop, starting before the plan
    const double t = static_cast<double>(k) * 0.01;
    RC_ASSERT(same(reference.at(t, cursor), reference.at(t)));
  }
  // Jumps in either direction, as a console scrubbing through the plan would.
  for (const int permille : *rc::gen::container<std::vector<int>>(rc::gen::inRange(-50, 1051))) {
    const double t = plan.duration_s() * permille / 1000.0;
    RC_ASSERT(same(reference.at(t, cursor), reference.at(t)));
  }
}

RC_GTEST_PROP(ReferenceTrajectoryProperty, AxisPeakSpeedIsTheCheckersBound, ()) {
  // What the checker compares with the speed limit is what the engine then asks of the trunk.
  const Plan plan = *plans();
  const ReferenceTrajectory reference = build(plan);
  for (const Segment& segment : plan.segments) {
    const ReferenceSample mid = reference.at(segment.start_s + segment.duration_s / 2.0);
    for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
      const double delta = segment.to[kTrunkAxes[a]] - segment.from[kTrunkAxes[a]];
      RC_ASSERT(std::abs(std::abs(mid.posture_rate_deg_s[a]) -
                         sigmoid_peak_speed(delta, segment.duration_s)) <= 1e-12);
    }
  }
}

// --- plans built by hand -----------------------------------------------------------------------

TEST(ReferenceTrajectory, WarmUpCyclesReachIOverNOfTheAmplitudeThroughTheMap) {
  // `warm-up 4 cycles { flexion 40 deg in 16 s  neutral in 16 s }`, expanded as the language does.
  constexpr int kCycles = 4;
  PlanBuilder builder;
  for (int i = 1; i <= kCycles; ++i)
    builder.move_to(flexion(40.0 * i / kCycles), 16.0).move_to(kNeutral, 16.0);
  const ReferenceTrajectory reference = build(builder.plan());
  const JointVector full = shipped_map().joints_deg(flexion(40.0));
  for (int i = 1; i <= kCycles; ++i) {
    const double top_s = (i - 1) * 32.0 + 16.0;
    const ReferenceSample top = reference.at(top_s);  // start of the return: p = 0 there
    EXPECT_LE((top.position_deg - full * (double(i) / kCycles)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE(reference.at(top_s + 16.0).position_deg.cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(ReferenceTrajectory, FlexionMovesOnlyTheJointsTheMapCouples) {
  const ReferenceTrajectory reference = build(PlanBuilder{}.move_to(flexion(50.0), 20.0).plan());
  const ReferenceSample mid = reference.at(10.0);
  const KinematicCoefficients& c = shipped_map().coefficients();
  for (Eigen::Index j = 0; j < 23; ++j) {
    EXPECT_NEAR(mid.position_deg[j], c(j, 0) * 25.0, 1e-12) << kJointNames[std::size_t(j)];
    EXPECT_NEAR(mid.velocity_deg_s[j], c(j, 0) * sigmoid_peak_speed(50.0, 20.0), 1e-12);
    EXPECT_NEAR(mid.acceleration_deg_s2[j], 0.0, 1e-12);  // the inflection point
  }
  EXPECT_EQ(mid.phase, 0.5);
  EXPECT_EQ(mid.segment, 0u);
}

TEST(ReferenceTrajectory, AnEmptyPlanRestsAtNeutral) {
  const ReferenceTrajectory reference = build(Plan{});
  EXPECT_EQ(reference.duration_s(), 0.0);
  for (const double t : {-1.0, 0.0, 5.0}) {
    const ReferenceSample s = reference.at(t);
    EXPECT_FALSE(s.segment.has_value());
    EXPECT_EQ(s.position_deg, JointVector::Zero());
    EXPECT_EQ(s.posture, kNeutral);
  }
}

TEST(ReferenceTrajectory, APlanMayStartLater) {
  Plan plan = PlanBuilder{}.move_to(flexion(30.0), 10.0).plan();
  plan.segments[0].start_s = 100.0;
  const ReferenceTrajectory reference = build(plan);
  EXPECT_EQ(reference.start_s(), 100.0);
  EXPECT_EQ(reference.end_s(), 110.0);
  EXPECT_FALSE(reference.at(99.99).segment.has_value());
  EXPECT_EQ(reference.at(105.0).phase, 0.5);
}

// --- maps that are not affine --------------------------------------------------------------------

TEST(ReferenceTrajectory, ATabulatedPathKeepsThePadsOnTheBodyAlongTheWholeMovement) {
  const test::PadKeepingMap map;
  const TrunkPosture target{45.0, 0.0, 10.0};
  const ReferenceTrajectory reference =
      build(PlanBuilder{}.move_to(target, 20.0).hold(5.0).move_to(kNeutral, 20.0).plan(), map);
  EXPECT_EQ(reference.path_table_count(), 2u);
  // Straight interpolation of the joints between the end poses (what the tabulation replaces)
  // leaves the pad-keeping path by degrees in mid-movement; the table stays on it.
  const JointVector start = map.joints_deg(kNeutral), end = map.joints_deg(target);
  double table_error = 0.0, straight_error = 0.0;
  for (double t = 0.0; t <= 45.0; t += 0.01) {
    const ReferenceSample s = reference.at(t);
    const JointVector exact = map.joints_deg(s.posture);
    table_error = std::max(table_error, (s.position_deg - exact).cwiseAbs().maxCoeff());
    if (t < 20.0)
      straight_error =
          std::max(straight_error, (start + (end - start) * s.phase - exact).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(table_error, 1e-4);
  EXPECT_GT(straight_error, 1.0);
}

TEST(ReferenceTrajectory, TabulatedVelocityAndAccelerationFollowTheChainRule) {
  const test::PadKeepingMap map;
  const ReferenceTrajectory reference =
      build(PlanBuilder{}.move_to({60.0, -20.0, 18.0}, 12.0).plan(), map);
  const double h = 1e-4;
  for (double t = 0.5; t < 12.0; t += 0.5) {
    const JointVector exact_velocity = (map.joints_deg(reference.at(t + h).posture) -
                                        map.joints_deg(reference.at(t - h).posture)) /
                                       (2.0 * h);
    const JointVector fd_acceleration =
        (reference.at(t + h).velocity_deg_s - reference.at(t - h).velocity_deg_s) / (2.0 * h);
    EXPECT_LT((reference.at(t).velocity_deg_s - exact_velocity).cwiseAbs().maxCoeff(), 1e-3) << t;
    EXPECT_LT((reference.at(t).acceleration_deg_s2 - fd_acceleration).cwiseAbs().maxCoeff(), 1e-3)
        << t;
  }
}

TEST(ReferenceTrajectory, RepeatedMovementsShareTheirTable) {
  const test::PadKeepingMap map;
  PlanBuilder builder;
  for (int i = 0; i < 5; ++i)
    builder.move_to(flexion(50.0), 20.0).hold(3.0).move_to(kNeutral, 20.0);
  const ReferenceTrajectory reference = build(builder.plan(), map);
  EXPECT_EQ(reference.segment_count(), 15u);
  EXPECT_EQ(reference.path_table_count(), 2u);
}

// --- plans the engine must refuse
// -----------------------------------------------------------------

std::vector<std::string> diagnostics_of(const Plan& plan, const KinematicMap& map = shipped_map()) {
  const Result<ReferenceTrajectory> result = ReferenceTrajectory::build(plan, map);
  EXPECT_FALSE(result.ok());
  std::vector<std::string> out;
  for (const Diagnostic& d : result.diagnostics)
    out.push_back(d.path + ":" + std::to_string(d.line) + ":" + std::to_string(d.column) + ": " +
                  d.message);
  return out;
}

TEST(ReferenceTrajectoryDiagnostics, GapsJumpsMovingHoldsAndBadDurations) {
  Plan plan = PlanBuilder{}
                  .move_to(flexion(30.0), 10.0)
                  .hold(2.0)
                  .move_to(kNeutral, 10.0)
                  .move_to(flexion(10.0), 5.0)
                  .plan();
  plan.segments[1].to = flexion(31.0);   // a hold that moves
  plan.segments[2].start_s += 0.5;       // a gap
  plan.segments[3].from = flexion(5.0);  // a jump
  plan.segments[3].duration_s = 0.0;     // and no duration
  EXPECT_EQ(diagnostics_of(plan),
            (std::vector<std::string>{
                "test.dorsa:2:1: segment 2: a hold must not move (from flexion 30, side flexion "
                "0, rotation 0 deg to flexion 31, side flexion 0, rotation 0 deg)",
                "test.dorsa:3:1: segment 3: starts at 12.5 s but segment 2 ends at 12 s",
                "test.dorsa:4:1: segment 4: needs a finite start and a positive duration (start "
                "22 s, duration 0 s)",
                "test.dorsa:4:1: segment 4: starts at 22 s but segment 3 ends at 22.5 s",
                "test.dorsa:4:1: segment 4: starts at flexion 5, side flexion 0, rotation 0 deg "
                "but segment 3 ends at flexion 0, side flexion 0, rotation 0 deg"}));
}

TEST(ReferenceTrajectoryDiagnostics, JointsBeyondTheirLimits) {
  // Flexion 90 deg is beyond the clinical maxima (the checker refuses it first); here the engine
  // sees it: alpha1 would need 0.525·90 = 47.25 deg.
  EXPECT_EQ(diagnostics_of(PlanBuilder{}.move_to(flexion(90.0), 30.0).plan()),
            std::vector<std::string>{"test.dorsa:1:1: segment 1: alpha1 would reach 47.25 deg, "
                                     "beyond its mechanical limits [-30, 45] deg"});
}

TEST(ReferenceTrajectoryDiagnostics, AMapWithoutFiniteAnswer) {
  // An inverse-kinematics map has no answer where an arm would have to stretch beyond its links;
  // here theta12 = acos(flexion / 50 deg), out of reach past 50 deg. The path to 55 deg crosses
  // that border between nodes of the table, which the check of every node finds.
  class ReachMap final : public KinematicMap {
   public:
    JointVector joints_deg(const TrunkPosture& p) const override {
      JointVector q = JointVector::Zero();
      q[1] = std::acos(std::min(p.flexion_deg, 55.0) / 50.0 - 0.05);
      return q;
    }
    const JointLimits& limits() const override { return limits_; }
    bool affine() const override { return false; }
    JointLimits limits_ = [] {
      JointLimits l{};
      for (JointLimit& one : l)
        one = {-180.0, 180.0};
      return l;
    }();
  } map;
  EXPECT_EQ(diagnostics_of(PlanBuilder{}.move_to(flexion(55.0), 30.0).plan(), map),
            std::vector<std::string>{"test.dorsa:1:1: segment 1: the kinematic map gives no "
                                     "finite angle for theta12"});
  EXPECT_TRUE(
      ReferenceTrajectory::build(PlanBuilder{}.move_to(flexion(50.0), 30.0).plan(), map).ok());
}

}  // namespace
}  // namespace dorsa::engine
