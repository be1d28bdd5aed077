// Eq. 11 per joint: the model terms in the right units, the start, saturation and anti-windup,
// and closed loops on a geared DC-motor joint with the potentiometer (single_joint_plant.hpp):
// what `twisting` adds to the published scheme.
#include "engine/control/joint_controller.hpp"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "engine/control/controller_settings.hpp"
#include "tests/control/single_joint_plant.hpp"

namespace dorsa::engine {
namespace {

using testing::arm_motor;
using testing::column_motor;
using testing::JointWorld;
using testing::kRadPerDeg;
using testing::run_single_joint;
using testing::SensorSpec;

/// A joint's settings from a variant's file in models/controllers/.
JointControlSettings variant(const std::string& name, bool column = true) {
  const Result<ControllerSettings> r = load_controller(DORSA_SOURCE_DIR "/models", name);
  EXPECT_TRUE(r.ok()) << name;
  return r.ok() ? r.value->joints[column ? column_joint_index(3) : arm_joint_index(1, 1)]
                : JointControlSettings{};
}

/// Only the model terms: no feedback, no differentiator feed.
JointControlSettings model_only() {
  JointControlSettings s;
  s.rate_estimator = RateEstimator::filtered_difference;
  return s;
}

TEST(JointController, ModelTermsInTheRightUnits) {
  const DcMotor motor = column_motor();
  const JointController c(model_only(), motor, 0.01);
  const double K = motor.torque_per_duty_N_m();
  JointControlState state;
  // Gravity: the duty that holds bias_i at rest is bias / (∂τ/∂d), in N·m whatever the degrees.
  JointOutput o = c.step(state, {10.0, 0.0, 0.0, 10.0, 0.5, 6.0, 0.0});
  EXPECT_NEAR(o.duty, 6.0 / K, 1e-12);
  // Reference feedforward: ẍ* = 100 deg/s² on M = 0.5 kg·m² needs 0.5·100·π/180 N·m.
  state = {};
  o = c.step(state, {10.0, 0.0, 100.0, 10.0, 0.5, 0.0, 0.0});
  EXPECT_NEAR(o.duty, 0.5 * 100.0 * kRadPerDeg / K, 1e-12);
  // Back-EMF along the reference speed: ẋ* / ω_nl of duty.
  state = {};
  o = c.step(state, {10.0, 30.0, 0.0, 10.0, 0.5, 0.0, 0.0});
  EXPECT_NEAR(o.duty, 30.0 * kRadPerDeg / motor.no_load_speed_rad_s(), 1e-12);
  // u_f = −p_i: the patient's measured torque is cancelled.
  state = {};
  o = c.step(state, {10.0, 0.0, 0.0, 10.0, 0.5, 0.0, -4.0});
  EXPECT_NEAR(o.duty, 4.0 / K, 1e-12);
}

TEST(JointController, EachModelTermCanBeSwitchedOff) {
  JointControlSettings s = model_only();
  s.model_terms = false;
  s.reference_feedforward = false;
  s.patient_compensation = false;
  const JointController c(s, column_motor(), 0.01);
  JointControlState state;
  EXPECT_EQ(c.step(state, {10.0, 30.0, 100.0, 10.0, 0.5, 6.0, -4.0}).duty, 0.0);
}

TEST(JointController, StartsFromTheFirstMeasurementWithoutAJump) {
  const JointController c(variant("twisting"), column_motor(), 0.01);
  JointControlState state;
  const JointOutput o = c.step(state, {5.0, 2.0, 0.0, 5.2, 0.4, 0.0, 0.0});
  EXPECT_NEAR(o.error_deg, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(o.error_rate_deg_s, -2.0);  // the joint is taken to be at rest
  EXPECT_DOUBLE_EQ(o.velocity_deg_s, 0.0);
  EXPECT_TRUE(state.started);
  EXPECT_EQ(state.differentiator.estimate, o.error_deg);
}

TEST(JointController, TwistingTermsAreSharesOfTheDutyRange) {
  // eq. 12 with r = r_duty·g_i: the sign terms add −r1_duty − r2_duty whatever the motor or M.
  JointControlSettings s = model_only();
  s.r1_duty = 0.05;
  s.r2_duty = 0.02;
  s.model_terms = false;
  s.rate_estimator = RateEstimator::super_twisting;
  for (const DcMotor& m : {column_motor(), arm_motor()})
    for (const double inertia : {0.02, 0.4}) {
      const JointController c(s, m, 0.01);
      JointControlState state;
      EXPECT_NEAR(c.step(state, {0.0, -1.0, 0.0, 1.0, inertia, 0.0, 0.0}).duty, -0.07, 1e-12);
    }
}

TEST(JointController, LinearTermsAreAVelocityLoop) {
  // duty = −k_p δ_a / ω_nl: 1° of error asks for k_p °/s, on either motor.
  JointControlSettings s = model_only();
  s.kp_per_s = 20.0;
  s.model_terms = false;
  for (const DcMotor& m : {column_motor(), arm_motor()}) {
    const JointController c(s, m, 0.01);
    JointControlState state;
    const double duty = c.step(state, {0.0, 0.0, 0.0, 0.5, 0.4, 0.0, 0.0}).duty;
    EXPECT_NEAR(duty * m.no_load_speed_rad_s() / kRadPerDeg, -10.0, 1e-9);
  }
}

TEST(JointController, SaturatesAtTheSupplyAndDoesNotWindUp) {
  JointControlSettings s = model_only();
  s.kp_per_s = 1000.0;
  s.ki_per_s2 = 1000.0;
  s.integral_limit_duty = 0.5;
  const JointController c(s, column_motor(), 0.01);
  JointControlState state;
  JointOutput o;
  for (int k = 0; k < 100; ++k)
    o = c.step(state, {0.0, 0.0, 0.0, 10.0, 0.4, 0.0, 0.0});
  EXPECT_TRUE(o.saturated);
  EXPECT_EQ(o.duty, -1.0);
  EXPECT_LT(o.unclamped_duty, -1.0);
  // The integral would push further into saturation from the first tick on: frozen.
  EXPECT_EQ(state.integral_duty, 0.0);
  // Unsaturated, it integrates up to its clamp.
  JointControlSettings slow = s;
  slow.kp_per_s = 0.0;
  const JointController d(slow, column_motor(), 0.01);
  JointControlState free;
  for (int k = 0; k < 2000; ++k)
    o = d.step(free, {0.0, 0.0, 0.0, 0.3, 0.4, 0.0, 0.0});
  EXPECT_DOUBLE_EQ(free.integral_duty, -0.5);
  EXPECT_FALSE(o.saturated);
}

// The test of docs/control.md ("Why twisting adds what it adds"): the column's joint, a
// constant unmeasured load torque of 5 N·m (10 % of the motor's stall torque: a patient's
// resistance the pads do not see), gravity known only to 20 %, gear friction, M 20 % heavier than
// nominal, the 10-bit ADC. `twisting` (integral + feedforward) tracks within 0.3°; the published
// scheme, with gains that keep it near the reference at all, misses by more than 0.5° and
// chatters by an order of magnitude more.
TEST(JointControllerClosedLoop, TwistingBeatsThePublishedSchemeUnderAnUnmeasuredLoad) {
  JointWorld world;
  world.load_N_m = 5.0;
  const auto twisting = run_single_joint(variant("twisting"), column_motor(), world);
  const auto paper = run_single_joint(variant("twisting-paper"), column_motor(), world);
  EXPECT_LT(twisting.max_error_deg, 0.3);
  EXPECT_GT(paper.max_error_deg, 0.5);
  EXPECT_GT(paper.max_error_deg, 3.0 * twisting.max_error_deg);
  EXPECT_GT(paper.hold_dither_deg, 10.0 * twisting.hold_dither_deg);
  EXPECT_EQ(twisting.saturated_ticks, 0);
  EXPECT_LT(twisting.velocity_error_rms_deg_s, 2.0);
}

TEST(JointControllerClosedLoop, PublishedSchemeIsPushedOffWithSmallGains) {
  // Eq. 30 without f_i must dominate the back-EMF at the reference speed (22.4 deg/s against
  // the shipped column's 285 deg/s no-load speed: ≈ 8 % of the duty range) with its sign terms
  // alone: with gains that do not (together under 4 %), it is degrees off.
  JointControlSettings s = variant("twisting-paper");
  s.r1_duty = 0.025;
  s.r2_duty = 0.0125;
  s.lipschitz_duty = 0.15;
  JointWorld world;
  world.load_N_m = 5.0;
  EXPECT_GT(run_single_joint(s, column_motor(), world).max_error_deg, 5.0);
}

TEST(JointControllerClosedLoop, IntegralActionIsWhatRejectsTheLoad) {
  // Without the integral the same twisting gains cannot hold the load: the PI terms carry it.
  JointControlSettings s = variant("twisting");
  s.ki_per_s2 = 0.0;
  JointWorld world;
  world.load_N_m = 5.0;
  const auto without = run_single_joint(s, column_motor(), world);
  const auto with = run_single_joint(variant("twisting"), column_motor(), world);
  EXPECT_GT(without.max_error_deg, 2.0 * with.max_error_deg);
}

TEST(JointControllerClosedLoop, OneSetOfGainsFitsTheColumnAndTheArms) {
  // The same file on an arm's motor (lighter: 34 N·m stall against the column's 271, 200:1)
  // with an unmeasured stiffness-like load: the gain scaling makes the arm as good as the column.
  JointWorld arm;
  arm.nominal_inertia_kg_m2 = 0.02;
  arm.gravity_N_m = 0.3;
  arm.friction_N_m = 0.15;
  arm.stiffness_N_m_per_rad = 1.3;  // 1 N·m at 45°: 3 % of the arm's stall torque
  for (const std::string name : {"twisting", "twisting-implicit"}) {
    const auto f = run_single_joint(variant(name, false), arm_motor(), arm);
    EXPECT_LT(f.max_error_deg, 0.3) << name;
    EXPECT_EQ(f.saturated_ticks, 0) << name;
  }
}

TEST(JointControllerClosedLoop, ImplicitVariantTracksAsWellAndChattersLessWithoutTheSensorNoise) {
  JointWorld world;
  world.load_N_m = 5.0;
  const auto ex = run_single_joint(variant("twisting"), column_motor(), world);
  const auto im = run_single_joint(variant("twisting-implicit"), column_motor(), world);
  EXPECT_LT(im.max_error_deg, 0.3);
  EXPECT_LT(im.max_error_deg, 1.3 * ex.max_error_deg);
  // The ADC's ±0.05° noise dithers both alike. Without it (an ideal sensor behind the same
  // 25 Hz filter) the implicit discretizations' freedom from numerical chattering shows: less
  // than half the explicit scheme's hold dither.
  const SensorSpec ideal{0.0, 0.0, 25.0};
  const auto ex_ideal = run_single_joint(variant("twisting"), column_motor(), world, ideal);
  const auto im_ideal =
      run_single_joint(variant("twisting-implicit"), column_motor(), world, ideal);
  EXPECT_LT(im_ideal.hold_dither_deg, 0.5 * ex_ideal.hold_dither_deg);
}

TEST(JointControllerClosedLoop, PdDroopsUnderTheLoadWhereTheIntegralDoesNot) {
  JointWorld world;
  world.load_N_m = 5.0;
  const auto pd = run_single_joint(variant("pd"), column_motor(), world);
  const auto tw = run_single_joint(variant("twisting"), column_motor(), world);
  EXPECT_GT(pd.max_error_deg, 1.5 * tw.max_error_deg);
  EXPECT_LT(pd.max_error_deg, 2.0);  // bounded: load / k_p
}

}  // namespace
}  // namespace dorsa::engine
