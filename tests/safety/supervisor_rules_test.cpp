// The supervisor's newer rules on synthetic frames: each rule, its boundary and its persistence
// (plausibility of the potentiometers, speeds, saturation, the pads' contact, the attach check
// and its tare, the ISO/TS 15066 ceiling).
#include <algorithm>

#include <gtest/gtest.h>

#include "engine/safety/safety_supervisor.hpp"

namespace dorsa::engine {
namespace {

constexpr double T = 0.01;

SupervisedMachine machine() {
  SupervisedMachine m;
  m.range.fill(JointLimit{-60.0, 60.0});
  m.max_motor_speed_deg_s = JointVector::Constant(300.0);
  m.trunk_from_column(0, 0) = 1.0;  // flexion rate = alpha1's rate
  return m;
}

class RulesTest : public ::testing::Test {
 protected:
  SafetySettings settings_;
  SafetySupervisor supervisor_{settings_, machine()};
  SensorFrame frame_;
  JointVector reference_ = JointVector::Zero();
  PadForces limit_ = uniform_pad_forces(50.0);
  PlantHealth health_;
  double speed_limit_ = 0.0;
  std::size_t saturated_ = 0;
  bool driving_ = true;
  const JointVector* beyond_plan_ = nullptr;

  SafetyAssessment tick() {
    ++frame_.sequence;
    frame_.t_s += T;
    return supervisor_.assess(SupervisorInput{frame_, reference_, limit_, health_, T, speed_limit_,
                                              saturated_, driving_, beyond_plan_});
  }
  /// Moves joint j (reading and reference) at a steady speed; the first assessment not to
  /// proceed, or proceed after `ticks`.
  SafetyAssessment move(std::size_t j, double speed_deg_s, int ticks, int* at = nullptr) {
    for (int k = 0; k < ticks; ++k) {
      frame_.angle_deg[j] += speed_deg_s * T;
      reference_[j] = frame_.angle_deg[j];
      const SafetyAssessment a = tick();
      if (a.action != SafetyAction::proceed) {
        if (at) *at = k;
        return a;
      }
    }
    return {};
  }
};

TEST_F(RulesTest, AReadingThatJumpsMoreThanItsMotorCanMoveIsACategory0Fault) {
  const double most = settings_.jump_factor * 300.0 * T;  // 4.5 deg in one tick
  tick();
  frame_.angle_deg[7] = most - 1e-6;
  reference_[7] = frame_.angle_deg[7];
  EXPECT_EQ(tick().action, SafetyAction::proceed);
  frame_.angle_deg[7] += most + 1e-3;
  reference_[7] = frame_.angle_deg[7];
  const SafetyAssessment a = tick();
  EXPECT_EQ(a.action, SafetyAction::fault);
  EXPECT_EQ(a.reason, SafetyReason::sensor_jump);
  EXPECT_EQ(a.index, 7u);
  EXPECT_NEAR(a.limit, most, 1e-12);
  EXPECT_NE(describe(a).find("theta32"), std::string::npos) << describe(a);
}

TEST_F(RulesTest, AFrozenReadingWhileTheReferenceMovesIsStuck) {
  tick();
  // The reference moves 1/16 deg a tick (exact in binary), the reading not at all: stuck once it
  // has gone beyond 1 deg.
  int k = 0;
  SafetyAssessment a;
  for (; k < 100; ++k) {
    reference_[20] += 0.0625;
    a = tick();
    if (a.action != SafetyAction::proceed) break;
  }
  EXPECT_EQ(a.action, SafetyAction::fault);
  EXPECT_EQ(a.reason, SafetyReason::sensor_stuck);
  EXPECT_EQ(a.index, 20u);
  EXPECT_EQ(k, 16);  // the 17th step is the first beyond 1 deg
}

TEST_F(RulesTest, AReadingThatChangesIsNotStuckAndNeitherIsOneThatIsNotDriven) {
  tick();
  for (int k = 0; k < 200; ++k) {
    reference_[20] += 0.05;
    if (k % 10 == 0) frame_.angle_deg[20] = reference_[20];  // one ADC step now and then
    ASSERT_EQ(tick().action, SafetyAction::proceed) << k;
  }
  driving_ = false;  // power off: nothing is driven, a still reading is no fault
  for (int k = 0; k < 200; ++k) {
    reference_[21] += 0.01;
    ASSERT_EQ(tick().action, SafetyAction::proceed) << k;
  }
}

TEST_F(RulesTest, AJointFasterThanItsPlanAllowsIsAProtectiveStop) {
  JointVector planned = JointVector::Constant(10.0);
  supervisor_.set_planned_joint_speeds(planned);
  const double most = settings_.joint_speed_factor * 10.0 + settings_.joint_speed_margin_deg_s;
  EXPECT_EQ(move(2, most - 0.1, 100).action, SafetyAction::proceed);
  int at = -1;
  const SafetyAssessment a = move(2, most + 0.5, 100, &at);
  EXPECT_EQ(a.action, SafetyAction::stop);
  EXPECT_EQ(stop_category(a.action), StopCategory::category_1);
  EXPECT_EQ(a.reason, SafetyReason::joint_speed);
  EXPECT_EQ(a.index, 2u);
  // Seen within the measuring window.
  EXPECT_LE(at, static_cast<int>(settings_.speed_window_s / T));
}

// A joint that starts 3° off its (still) reference and closes the error in 0.25 s moves at
// 12 deg/s, beyond the 5 deg/s a still joint may: closing its own error is not a runaway. The
// same speed away from the reference is one.
TEST_F(RulesTest, AJointClosingItsErrorMayMoveFasterThanOneRunningAway) {
  supervisor_.set_planned_joint_speeds(JointVector::Zero());
  const double speed_deg_s = 12.0;
  ASSERT_GT(speed_deg_s, settings_.joint_speed_margin_deg_s);
  frame_.angle_deg[4] = 3.0;  // the reference stays at 0
  for (int k = 0; k < 40; ++k) {
    ASSERT_EQ(tick().action, SafetyAction::proceed) << "settling, tick " << k;
  }
  for (int k = 0; frame_.angle_deg[4] > 0.0; ++k) {
    frame_.angle_deg[4] = std::max(0.0, frame_.angle_deg[4] - speed_deg_s * T);
    ASSERT_EQ(tick().action, SafetyAction::proceed) << "closing, tick " << k;
  }
  for (int k = 0; k < 60; ++k)
    ASSERT_EQ(tick().action, SafetyAction::proceed) << k;
  SafetyAssessment a;
  for (int k = 0; k < 30 && a.action == SafetyAction::proceed; ++k) {
    frame_.angle_deg[4] += speed_deg_s * T;  // away: below the tracking rule's 5° throughout
    a = tick();
  }
  EXPECT_EQ(a.action, SafetyAction::stop);
  EXPECT_EQ(a.reason, SafetyReason::joint_speed);
  EXPECT_EQ(a.index, 4u);
}

TEST_F(RulesTest, AJointGivingWayForTheForceYieldMayMoveAsFastAsTheYieldCommands) {
  supervisor_.set_planned_joint_speeds(JointVector::Zero());
  const double speed_deg_s = settings_.joint_speed_margin_deg_s + 4.0;
  const SafetyAssessment unexplained = move(7, speed_deg_s, 100);
  EXPECT_EQ(unexplained.action, SafetyAction::stop);
  EXPECT_EQ(unexplained.reason, SafetyReason::joint_speed);

  supervisor_.restart();
  JointVector yield_deg_s = JointVector::Zero();
  yield_deg_s[7] = -4.5;  // the yield's command, either sign: its size is allowed
  beyond_plan_ = &yield_deg_s;
  EXPECT_EQ(move(7, speed_deg_s, 100).action, SafetyAction::proceed);
  const SafetyAssessment beyond_even_that = move(7, speed_deg_s + 1.0, 100);
  EXPECT_EQ(beyond_even_that.action, SafetyAction::stop);
  EXPECT_EQ(beyond_even_that.index, 7u);
}

TEST_F(RulesTest, ATrunkFasterThanTheSegmentsSpeedLimitIsAProtectiveStop) {
  speed_limit_ = 10.0;
  const double most = settings_.trunk_speed_factor * speed_limit_;
  const std::size_t alpha1 = column_joint_index(1);
  EXPECT_EQ(move(alpha1, most - 0.1, 100).action, SafetyAction::proceed);
  const SafetyAssessment a = move(alpha1, most + 0.5, 100);
  EXPECT_EQ(a.action, SafetyAction::stop);
  EXPECT_EQ(a.reason, SafetyReason::trunk_speed);
  EXPECT_EQ(a.index, 0u);
  EXPECT_NE(describe(a).find("trunk flexion"), std::string::npos) << describe(a);
}

TEST_F(RulesTest, SaturationThatPersistsIsAProtectiveStopAndABreakStartsItAfresh) {
  saturated_ = 2;
  const int most = static_cast<int>(std::lround(settings_.max_saturation_s / T));
  for (int k = 0; k < most - 1; ++k)
    ASSERT_EQ(tick().action, SafetyAction::proceed) << k;
  saturated_ = 0;
  EXPECT_EQ(tick().action, SafetyAction::proceed);  // a break
  saturated_ = 2;
  for (int k = 0; k < most - 1; ++k)
    ASSERT_EQ(tick().action, SafetyAction::proceed) << k;
  SafetyAssessment a;
  for (int k = 0; k < 3 && a.action == SafetyAction::proceed; ++k)
    a = tick();
  EXPECT_EQ(a.action, SafetyAction::stop);
  EXPECT_EQ(a.reason, SafetyReason::saturation);
  EXPECT_EQ(a.index, 2u);
}

TEST_F(RulesTest, TheAttachCheckNamesThePadOutsideItsWindow) {
  frame_.pad_force_N = uniform_pad_forces(8.0);
  frame_.pad_force_N[4] = settings_.attach_min_N - 0.1;
  SafetyAssessment a = supervisor_.attach(frame_);
  EXPECT_EQ(a.reason, SafetyReason::not_attached);
  EXPECT_EQ(a.index, 4u);
  EXPECT_NE(describe(a).find("pad 5 (hip_left)"), std::string::npos) << describe(a);
  frame_.pad_force_N[4] = settings_.attach_max_N + 0.1;
  EXPECT_EQ(supervisor_.attach(frame_).reason, SafetyReason::not_attached);
  frame_.pad_force_N[4] = settings_.attach_max_N;
  EXPECT_EQ(supervisor_.attach(frame_).reason, SafetyReason::none);
}

TEST_F(RulesTest, ForcesCountFromTheAttachTare) {
  frame_.pad_force_N = uniform_pad_forces(8.0);
  ASSERT_EQ(supervisor_.attach(frame_).reason, SafetyReason::none);
  frame_.pad_force_N[1] = 8.0 + 49.9;
  EXPECT_EQ(tick().action, SafetyAction::proceed);
  frame_.pad_force_N[1] = 8.0 + 50.1;
  const SafetyAssessment a = tick();
  EXPECT_EQ(a.action, SafetyAction::hold);
  EXPECT_NEAR(a.value, 50.1, 1e-9);
  EXPECT_NEAR(supervisor_.interaction_force_N(frame_)[1], 50.1, 1e-9);
}

TEST_F(RulesTest, APadThatLosesContactIsAProtectiveStopOnlyWhenItPersists) {
  settings_.contact_lost_s = 0.1;  // off in the shipped settings (docs/safety.md)
  supervisor_ = SafetySupervisor(settings_, machine());
  frame_.pad_force_N = uniform_pad_forces(8.0);
  ASSERT_EQ(supervisor_.attach(frame_).reason, SafetyReason::none);
  frame_.pad_force_N[3] = settings_.contact_lost_N + 0.01;  // light, but in contact
  for (int k = 0; k < 100; ++k)
    ASSERT_EQ(tick().action, SafetyAction::proceed) << k;
  frame_.pad_force_N[3] = 0.2;
  for (int k = 0; k < 5; ++k)
    ASSERT_EQ(tick().action, SafetyAction::proceed) << k;
  frame_.pad_force_N[3] = 5.0;  // back: the count starts afresh
  EXPECT_EQ(tick().action, SafetyAction::proceed);
  frame_.pad_force_N[3] = 0.2;
  int k = 0;
  SafetyAssessment a;
  for (; k < 50 && a.action == SafetyAction::proceed; ++k)
    a = tick();
  EXPECT_EQ(a.action, SafetyAction::stop);
  EXPECT_EQ(a.reason, SafetyReason::contact_lost);
  EXPECT_EQ(a.index, 3u);
  EXPECT_NEAR(k * T, settings_.contact_lost_s + T, 1.5 * T);
}

TEST_F(RulesTest, TheContactRuleIsOffUnlessItsTimeIsSet) {
  frame_.pad_force_N = uniform_pad_forces(8.0);
  ASSERT_EQ(supervisor_.attach(frame_).reason, SafetyReason::none);
  frame_.pad_force_N[3] = 0.0;
  for (int k = 0; k < 100; ++k)
    ASSERT_EQ(tick().action, SafetyAction::proceed) << k;
}

TEST_F(RulesTest, ThereIsNoContactRuleForTheFreeOrthosis) {
  settings_.contact_lost_s = 0.1;
  supervisor_ = SafetySupervisor(settings_, machine());
  supervisor_.attach_without_body();
  for (int k = 0; k < 100; ++k)
    ASSERT_EQ(tick().action, SafetyAction::proceed) << k;
}

TEST_F(RulesTest, APadAboveItsRegionsCeilingIsACategory0Stop) {
  limit_ = uniform_pad_forces(100.0);  // a stop fraction of 1.5 would allow 150 N
  frame_.pad_force_N[2] = iso_ts_15066_quasi_static_N(BodyRegion::abdomen);
  EXPECT_NE(tick().reason, SafetyReason::pad_ceiling);
  frame_.pad_force_N[2] += 0.1;
  const SafetyAssessment a = tick();
  EXPECT_EQ(a.action, SafetyAction::fault);
  EXPECT_EQ(a.reason, SafetyReason::pad_ceiling);
  EXPECT_EQ(a.index, 2u);
}

TEST_F(RulesTest, ARestartForgetsTimersButNotTheTare) {
  frame_.pad_force_N = uniform_pad_forces(8.0);
  ASSERT_EQ(supervisor_.attach(frame_).reason, SafetyReason::none);
  frame_.pad_force_N[0] = 8.0 + 55.0;
  ASSERT_EQ(tick().action, SafetyAction::hold);
  supervisor_.restart();
  EXPECT_FALSE(supervisor_.holding());
  EXPECT_DOUBLE_EQ(supervisor_.tare_N()[0], 8.0);
}

TEST(SupervisedMachine, TheTrunkRatesComeBackFromTheColumnsByTheMapsInverse) {
  // A map whose column joints are a fixed linear function of the posture.
  struct Map final : KinematicMap {
    JointVector joints_deg(const TrunkPosture& p) const override {
      JointVector q = JointVector::Zero();
      q[column_joint_index(1)] = 0.5 * p.flexion_deg + 0.1 * p.rotation_deg;
      q[column_joint_index(2)] = 0.5 * p.flexion_deg;
      q[column_joint_index(3)] = 0.4 * p.side_flexion_deg;
      q[column_joint_index(4)] = 0.6 * p.side_flexion_deg;
      q[column_joint_index(5)] = 1.0 * p.rotation_deg;
      return q;
    }
    const JointLimits& limits() const override { return range; }
    bool affine() const override { return true; }
    JointLimits range{};
  } map;
  const SupervisedMachine m = supervised_machine(map, JointVector::Constant(300.0));
  const TrunkPosture rate{3.0, -2.0, 5.0};
  const Eigen::Vector3d back = m.trunk_from_column * map.joints_deg(rate).tail<kColumnJointCount>();
  EXPECT_NEAR(back[0], 3.0, 1e-9);
  EXPECT_NEAR(back[1], -2.0, 1e-9);
  EXPECT_NEAR(back[2], 5.0, 1e-9);
}

}  // namespace
}  // namespace dorsa::engine
