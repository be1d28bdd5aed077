// The start ramp's decision on its own: the tolerance, the bound, the joints' ranges, and a
// duration that keeps the blend's peak speed to its share of the supervisor's speed rules.
#include "engine/safety/start_ramp.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace dorsa::engine {
namespace {

struct Case {
  SafetySettings settings;
  JointLimits range{};
  JointVector measured = JointVector::Zero();
  JointVector start = JointVector::Zero();
  JointVector peak = JointVector::Zero();
  Eigen::Matrix<double, 3, 5> trunk = Eigen::Matrix<double, 3, 5>::Zero();
  double trunk_limit_deg_s = 0.0;
  const TrunkPosture* posture = nullptr;
  double off_map_deg = 0.0;
  std::size_t off_map_joint = 0;

  Case() {
    for (JointLimit& r : range)
      r = {-40.0, 40.0};
  }
  StartRampDecision decide() const {
    return decide_start_ramp({measured, start, range, peak, trunk, trunk_limit_deg_s, posture,
                              TrunkPosture{}, off_map_deg, off_map_joint},
                             settings);
  }
};

TEST(StartRampDecision, WithinTheToleranceThePlanStartsAtOnce) {
  Case c;
  c.measured[3] = c.settings.start_ramp_tolerance_deg;
  EXPECT_EQ(c.decide().verdict, StartRampVerdict::on_start);
  c.measured[3] = c.settings.start_ramp_tolerance_deg + 0.01;
  const StartRampDecision d = c.decide();
  EXPECT_EQ(d.verdict, StartRampVerdict::ramp);
  EXPECT_EQ(d.joint, 3U);
}

TEST(StartRampDecision, TheDurationKeepsThePeakSpeedToItsShareOfTheJointSpeedRule) {
  Case c;
  c.measured[7] = 6.0;
  c.settings.joint_speed_factor = 1.5;
  c.settings.joint_speed_margin_deg_s = 5.0;
  c.peak[7] = 4.0;  // the rule allows 1.5 · 4 + 5 = 11 deg/s; the ramp's share 0.5: 5.5 deg/s
  const StartRampDecision d = c.decide();
  ASSERT_EQ(d.verdict, StartRampVerdict::ramp);
  EXPECT_NEAR(d.duration_s, 1.875 * 6.0 / 5.5, 1e-12);
  EXPECT_EQ(d.limiting, 7U);
  EXPECT_FALSE(d.trunk);
  EXPECT_FALSE(d.at_minimum);
  // A joint the plan does not move gets the rule's margin only: slower.
  c.peak[7] = 0.0;
  EXPECT_NEAR(c.decide().duration_s, 1.875 * 6.0 / 2.5, 1e-12);
  // Never shorter than a restart's ramp.
  c.measured[7] = 1.2;  // beyond the tolerance, yet a short way
  EXPECT_EQ(c.decide().duration_s, c.settings.restart_ramp_s);
  EXPECT_TRUE(c.decide().at_minimum);
}

TEST(StartRampDecision, TheTrunkSpeedRuleCanSetTheDuration) {
  Case c;
  c.peak.setConstant(100.0);  // the joint rules allow a lot
  c.measured.tail<kColumnJointCount>().setConstant(-4.0);
  c.trunk(0, 0) = c.trunk(0, 1) = c.trunk(0, 2) = c.trunk(0, 3) = c.trunk(0, 4) = 1.0;
  c.settings.trunk_speed_factor = 2.0;
  c.trunk_limit_deg_s = 4.0;  // trunk flexion 20° away; allowed 0.5 · 2 · 4 = 4 deg/s
  const StartRampDecision d = c.decide();
  ASSERT_EQ(d.verdict, StartRampVerdict::ramp);
  EXPECT_TRUE(d.trunk);
  EXPECT_EQ(d.limiting, 0U);
  EXPECT_NEAR(d.duration_s, 1.875 * 20.0 / 4.0, 1e-12);
}

TEST(StartRampDecision, BeyondTheBoundOrOffTheMapOrOutsideARangeItIsRefused) {
  Case c;
  c.measured[2] = 12.0;
  TrunkPosture posture{0.0, 0.0, -(c.settings.start_ramp_max_deg + 0.1)};
  c.posture = &posture;
  StartRampDecision d = c.decide();
  EXPECT_EQ(d.verdict, StartRampVerdict::too_far);
  EXPECT_EQ(d.axis, 2U);
  EXPECT_NEAR(d.posture_distance_deg, c.settings.start_ramp_max_deg + 0.1, 1e-12);
  posture.rotation_deg = -c.settings.start_ramp_max_deg;
  EXPECT_EQ(c.decide().verdict, StartRampVerdict::ramp);
  c.off_map_deg = c.settings.start_ramp_max_off_map_deg + 0.1;
  c.off_map_joint = 4;
  d = c.decide();
  EXPECT_EQ(d.verdict, StartRampVerdict::off_map);
  EXPECT_EQ(d.joint, 4U);
  EXPECT_NEAR(d.distance_deg, c.settings.start_ramp_max_off_map_deg + 0.1, 1e-12);
  c.posture = nullptr;  // without a map only the ranges bound it
  c.measured[2] = 39.0;
  EXPECT_EQ(c.decide().verdict, StartRampVerdict::ramp);
  c.measured[2] = 0.0;
  c.range[5] = {-10.0, 10.0};
  c.measured[5] = 10.0 + c.settings.joint_limit_margin_deg + 0.1;
  d = c.decide();
  EXPECT_EQ(d.verdict, StartRampVerdict::outside_range);
  EXPECT_EQ(d.joint, 5U);
  c.measured[5] = 10.0 + c.settings.joint_limit_margin_deg;  // within the margin: ramped in
  EXPECT_EQ(c.decide().verdict, StartRampVerdict::ramp);
  c.measured[5] = std::nan("");
  EXPECT_EQ(c.decide().verdict, StartRampVerdict::outside_range);
}

}  // namespace
}  // namespace dorsa::engine
