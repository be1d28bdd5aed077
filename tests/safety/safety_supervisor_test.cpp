#include "engine/safety/safety_supervisor.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace dorsa::engine {
namespace {

JointLimits wide_limits() {
  JointLimits limits;
  limits.fill(JointLimit{-30.0, 30.0});
  return limits;
}

class SupervisorTest : public ::testing::Test {
 protected:
  SafetySettings settings_;
  SafetySupervisor supervisor_{settings_, wide_limits()};
  SensorFrame frame_;
  JointVector reference_ = JointVector::Zero();
  PadForces limit_ = uniform_pad_forces(50.0);
  PlantHealth health_;

  SafetyAssessment tick() {
    ++frame_.sequence;
    return supervisor_.assess(frame_, reference_, limit_, health_, 0.01);
  }
};

TEST_F(SupervisorTest, ProceedsWhenEverythingIsNominal) {
  frame_.pad_force_N = uniform_pad_forces(20.0);
  EXPECT_EQ(tick().action, SafetyAction::proceed);
}

TEST_F(SupervisorTest, HoldsAboveTheForceLimitAndResumesBelowTheHysteresis) {
  frame_.pad_force_N[2] = 51.0;
  const SafetyAssessment held = tick();
  EXPECT_EQ(held.action, SafetyAction::hold);
  EXPECT_EQ(held.reason, SafetyReason::pad_force);
  EXPECT_EQ(held.index, 2u);
  frame_.pad_force_N[2] = 45.0;  // below the limit but above 80 % of it: still holding
  EXPECT_EQ(tick().action, SafetyAction::hold);
  frame_.pad_force_N[2] = 39.0;
  EXPECT_EQ(tick().action, SafetyAction::proceed);
  EXPECT_FALSE(supervisor_.holding());
}

TEST_F(SupervisorTest, StopsWhenAForceHoldLastsTooLong) {
  frame_.pad_force_N[0] = 55.0;
  const int ticks = static_cast<int>(settings_.max_force_hold_s / 0.01);
  for (int i = 0; i < ticks - 1; ++i)
    ASSERT_EQ(tick().action, SafetyAction::hold) << i;
  EXPECT_EQ(tick().action, SafetyAction::hold);
  const SafetyAssessment stopped = tick();
  EXPECT_EQ(stopped.action, SafetyAction::stop);
  EXPECT_EQ(stopped.reason, SafetyReason::force_hold_expired);
  EXPECT_EQ(stopped.index, 0u);
  EXPECT_DOUBLE_EQ(stopped.value, 55.0);
  EXPECT_NEAR(stopped.held_s, settings_.max_force_hold_s + 0.01, 1e-9);
  EXPECT_DOUBLE_EQ(stopped.limit, 50.0 * settings_.force_resume_fraction);  // had to fall below
  EXPECT_EQ(describe(stopped),
            "pad 1 (shoulder_left) still 55.0 N after 10.0 s of force hold; the therapy resumes "
            "only once every pad is below 40.0 N");
}

TEST_F(SupervisorTest, StopsAtOnceFarAboveTheLimit) {
  frame_.pad_force_N[5] = 50.0 * settings_.force_stop_fraction + 0.1;
  const SafetyAssessment a = tick();
  EXPECT_EQ(a.action, SafetyAction::stop);
  EXPECT_EQ(a.index, 5u);
}

TEST_F(SupervisorTest, AStrapPullingCountsLikeAPadPressing) {
  frame_.pad_force_N[3] = -60.0;  // the pad sensors are signed: − when the strap pulls
  const SafetyAssessment a = tick();
  EXPECT_EQ(a.action, SafetyAction::hold);
  EXPECT_EQ(a.index, 3u);
  EXPECT_DOUBLE_EQ(a.value, 60.0);
}

TEST_F(SupervisorTest, ThreeAxisCellsLimitTheMagnitudeThePatientFeels) {
  // 30 N normal and 40 N shear: 50 N felt. A normal-only cell would read 30 N and let it be.
  frame_.pad_force_N[4] = 30.0;
  frame_.pad_shear_x_N[4] = 24.0;
  frame_.pad_shear_y_N[4] = -32.0;
  frame_.pad_shear_sensed = true;
  EXPECT_DOUBLE_EQ(supervisor_.interaction_magnitude_N(frame_)[4], std::hypot(30.0, 24.0, 32.0));
  EXPECT_DOUBLE_EQ(supervisor_.interaction_force_N(frame_)[4], 30.0);  // τ_r takes the normal
  limit_[4] = 49.0;
  const SafetyAssessment a = tick();
  EXPECT_EQ(a.action, SafetyAction::hold);
  EXPECT_EQ(a.index, 4u);
  EXPECT_NEAR(a.value, std::hypot(30.0, 24.0, 32.0), 1e-12);
}

TEST_F(SupervisorTest, NormalCellsSeeNoShearWhateverTheFrameCarries) {
  frame_.pad_force_N[4] = 30.0;
  frame_.pad_shear_x_N[4] = 24.0;  // not a reading: the cells are normal-only
  frame_.pad_shear_sensed = false;
  limit_[4] = 49.0;
  EXPECT_EQ(tick().action, SafetyAction::proceed);
}

TEST_F(SupervisorTest, TheShearAtAttachIsTaredLikeThePreload) {
  frame_.pad_force_N = uniform_pad_forces(8.0);
  frame_.pad_shear_sensed = true;
  frame_.pad_shear_x_N[1] = 12.0;  // a dummy's weight hanging on the pad before anything moves
  ASSERT_EQ(supervisor_.attach(frame_).reason, SafetyReason::none);
  EXPECT_NEAR(supervisor_.interaction_magnitude_N(frame_)[1], 0.0, 1e-12);
  frame_.pad_force_N[1] = 8.0 + 30.0;
  frame_.pad_shear_x_N[1] = 12.0 - 40.0;
  EXPECT_NEAR(supervisor_.interaction_magnitude_N(frame_)[1], 50.0, 1e-12);
}

TEST_F(SupervisorTest, TheCeilingJudgesTheMagnitudeOfTheRawReading) {
  // abdomen_left (pad 3): 110 N ceiling. 90 N normal passes; with 70 N of shear it is 114 N felt.
  frame_.pad_force_N[2] = 90.0;
  frame_.pad_shear_sensed = true;
  frame_.pad_shear_y_N[2] = 70.0;
  limit_ = uniform_pad_forces(1000.0);
  const SafetyAssessment a = tick();
  EXPECT_EQ(a.action, SafetyAction::fault);
  EXPECT_EQ(a.reason, SafetyReason::pad_ceiling);
  EXPECT_EQ(a.index, 2u);
  EXPECT_NEAR(a.value, std::hypot(90.0, 70.0), 1e-12);
}

TEST_F(SupervisorTest, ANonNumberShearReadingIsAFault) {
  frame_.pad_shear_sensed = true;
  frame_.pad_shear_x_N[2] = std::numeric_limits<double>::quiet_NaN();
  const SafetyAssessment a = tick();
  EXPECT_EQ(a.action, SafetyAction::fault);
  EXPECT_EQ(a.reason, SafetyReason::invalid_reading);
  EXPECT_EQ(a.index, kJointCount + 2);
}

TEST_F(SupervisorTest, ForceLimitsArePerPad) {
  limit_[4] = 20.0;
  frame_.pad_force_N = uniform_pad_forces(25.0);  // fine for every pad but the fifth
  const SafetyAssessment a = tick();
  EXPECT_EQ(a.action, SafetyAction::hold);
  EXPECT_EQ(a.index, 4u);
}

TEST_F(SupervisorTest, StopsOnALargeTrackingError) {
  frame_.angle_deg[20] = settings_.max_tracking_error_deg + 0.5;
  const SafetyAssessment a = tick();
  EXPECT_EQ(a.action, SafetyAction::stop);
  EXPECT_EQ(a.reason, SafetyReason::tracking_error);
  EXPECT_EQ(a.index, 20u);
  EXPECT_NE(describe(a).find("alpha3"), std::string::npos);
}

TEST_F(SupervisorTest, AReadingBeyondTheMechanicalLimitIsACategory0Fault) {
  frame_.angle_deg[3] = 31.0;  // at the limit plus the margin: still believed
  reference_[3] = 29.0;
  EXPECT_EQ(tick().action, SafetyAction::proceed);
  frame_.angle_deg[3] = 31.05;  // a joint cannot pass its stop: the potentiometer lies
  const SafetyAssessment a = tick();
  EXPECT_EQ(a.action, SafetyAction::fault);
  EXPECT_EQ(stop_category(a.action), StopCategory::category_0);
  EXPECT_EQ(a.reason, SafetyReason::joint_range);
}

TEST_F(SupervisorTest, FaultsWhenTheSensorsGoStale) {
  tick();
  for (std::uint32_t i = 0; i < settings_.max_stale_frames; ++i)
    ASSERT_EQ(supervisor_.assess(frame_, reference_, limit_, health_, 0.01).action,
              SafetyAction::proceed);
  const SafetyAssessment a = supervisor_.assess(frame_, reference_, limit_, health_, 0.01);
  EXPECT_EQ(a.action, SafetyAction::fault);
  EXPECT_EQ(a.reason, SafetyReason::stale_sensors);
}

TEST_F(SupervisorTest, FaultsOnANonNumberReading) {
  frame_.pad_force_N[1] = std::numeric_limits<double>::quiet_NaN();
  const SafetyAssessment a = tick();
  EXPECT_EQ(a.action, SafetyAction::fault);
  EXPECT_EQ(a.reason, SafetyReason::invalid_reading);
  EXPECT_NE(describe(a).find("pad 2"), std::string::npos);
}

TEST_F(SupervisorTest, FaultsWhenThePlantReportsOne) {
  health_.fault = PlantFault::motor;
  EXPECT_EQ(tick().action, SafetyAction::fault);
}

}  // namespace
}  // namespace dorsa::engine
