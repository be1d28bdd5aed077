// The drive-response rule on synthetic frames: a drive commanded hard while its joint stays
// behind its reference (a dead motor or driver) is a protective stop after unresponsive_s; a
// healthy drive — one whose joint follows, moves at the speed its duty buys, or is asked for
// little — never is. Its boundary, its leaky count, and seeded random cases of both kinds.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "engine/safety/safety_supervisor.hpp"

namespace dorsa::engine {
namespace {

constexpr double T = 0.01;
constexpr double kNoLoad_deg_s = 300.0;

SupervisedMachine machine(double range_deg = 60.0) {
  SupervisedMachine m;
  m.range.fill(JointLimit{-range_deg, range_deg});
  m.max_motor_speed_deg_s = JointVector::Constant(kNoLoad_deg_s);
  return m;
}

class DriveResponse : public ::testing::Test {
 protected:
  SafetySettings settings_;
  SafetySupervisor supervisor_{settings_, machine()};
  SensorFrame frame_;
  JointVector reference_ = JointVector::Zero();
  JointVector duty_ = JointVector::Zero();
  PadForces limit_ = uniform_pad_forces(50.0);
  PlantHealth health_;
  bool driving_ = true;

  /// One tick of `supervisor` (the fixture's by default). Every reading dithers by ±0.1 mdeg,
  /// as a live potentiometer does, so that the stuck rule stays out of these tests.
  SafetyAssessment tick(SafetySupervisor* supervisor = nullptr) {
    ++frame_.sequence;
    frame_.t_s += T;
    SensorFrame dithered = frame_;
    dithered.angle_deg.array() += frame_.sequence % 2 == 0 ? 1e-4 : -1e-4;
    return (supervisor ? *supervisor : supervisor_)
        .assess(SupervisorInput{dithered, reference_, limit_, health_, T, 0.0, 0, driving_, nullptr,
                                &duty_});
  }
  /// Ticks until the speed window is full, the joints still and on their references.
  void settle() {
    for (int k = 0; k < 40; ++k)
      ASSERT_EQ(tick().action, SafetyAction::proceed);
  }
  /// Ticks with the present duty and error; the tick (from 0) at which it stopped, or −1.
  int ticks_until_stop(int ticks, SafetyAssessment* last = nullptr) {
    for (int k = 0; k < ticks; ++k) {
      const SafetyAssessment a = tick();
      if (a.action != SafetyAction::proceed) {
        if (last) *last = a;
        return k;
      }
    }
    return -1;
  }
  int most_ticks() const { return static_cast<int>(std::lround(settings_.unresponsive_s / T)); }
  int window_ticks() const { return static_cast<int>(std::lround(settings_.speed_window_s / T)); }
  /// A fault that starts at tick 0 trips once the window's means have crossed the bounds (within
  /// the speed window) and the count has passed unresponsive_s (one tick's rounding either way).
  void expect_trips_in_time(int at) const {
    EXPECT_GE(at, most_ticks() - 1);
    EXPECT_LE(at, most_ticks() + window_ticks() + 1);
  }
};

TEST_F(DriveResponse, ADriveCommandedHardWhoseJointStaysBehindIsAProtectiveStop) {
  settle();
  const std::size_t alpha2 = column_joint_index(2);
  reference_[alpha2] = 0.5;  // the joint is 0.5 deg behind, the drive pushes it forward
  frame_.angle_deg[alpha2] = 0.0;
  duty_[alpha2] = settings_.unresponsive_effort + 0.1;
  SafetyAssessment a;
  expect_trips_in_time(ticks_until_stop(3 * most_ticks(), &a));
  EXPECT_EQ(a.action, SafetyAction::stop);
  EXPECT_EQ(stop_category(a.action), StopCategory::category_1);
  EXPECT_EQ(a.reason, SafetyReason::drive_unresponsive);
  EXPECT_EQ(a.index, alpha2);
  EXPECT_NEAR(a.value, settings_.unresponsive_effort + 0.1, 1e-9);
  EXPECT_DOUBLE_EQ(a.limit, settings_.unresponsive_effort);
  EXPECT_GT(a.held_s, settings_.unresponsive_s);
  const std::string text = describe(a);
  EXPECT_NE(text.find("alpha2's drive does not respond"), std::string::npos) << text;
  EXPECT_NE(text.find("40 % of its stall torque"), std::string::npos) << text;
  EXPECT_NE(text.find("dead motor or driver"), std::string::npos) << text;
  EXPECT_EQ(safety_reason_name(a.reason), "drive_unresponsive");
}

TEST_F(DriveResponse, NegativeEffortAndAJointAheadIsTheSameFault) {
  settle();
  reference_[4] = -0.3;  // the joint is ahead (above its reference), the drive pulls it back
  duty_[4] = -0.6;
  SafetyAssessment a;
  expect_trips_in_time(ticks_until_stop(3 * most_ticks(), &a));
  EXPECT_EQ(a.reason, SafetyReason::drive_unresponsive);
  EXPECT_EQ(a.index, 4u);
}

TEST_F(DriveResponse, JustAboveBothBoundsItCountsJustBelowEitherNothingDoes) {
  settle();
  // Just below either bound: never.
  reference_[3] = settings_.unresponsive_error_deg + 0.05;
  duty_[3] = settings_.unresponsive_effort - 1e-3;
  EXPECT_EQ(ticks_until_stop(3 * most_ticks()), -1);
  reference_[3] = settings_.unresponsive_error_deg - 1e-3;  // (the dither is 0.1 mdeg)
  duty_[3] = 0.9;
  EXPECT_EQ(ticks_until_stop(3 * most_ticks()), -1);
  // Behind, but pushed the other way (a drive braking a joint the body drags ahead): not this
  // rule's fault.
  reference_[3] = 1.0;
  duty_[3] = -0.9;
  EXPECT_EQ(ticks_until_stop(3 * most_ticks()), -1);
  // Just above both bounds: counts.
  reference_[3] = settings_.unresponsive_error_deg + 1e-3;
  duty_[3] = settings_.unresponsive_effort + 1e-3;
  expect_trips_in_time(ticks_until_stop(3 * most_ticks()));
}

TEST_F(DriveResponse, AJointMovingAtTheSpeedItsDutyBuysIsAHealthyDrive) {
  // Duty 0.5 on a free joint buys 0.5 × ω_nl = 150 deg/s: the effort left at that speed is 0,
  // however far the reference runs ahead (a fast catch-up is the speed rules' business, off
  // here: no planned speeds). A joint with the room for it (±1000 deg).
  SafetySupervisor wide(settings_, machine(1000.0));
  for (int k = 0; k < 40; ++k)
    ASSERT_EQ(tick(&wide).action, SafetyAction::proceed);
  duty_[9] = 0.5;
  for (int k = 0; k < 3 * most_ticks(); ++k) {
    frame_.angle_deg[9] += 0.5 * kNoLoad_deg_s * T;
    reference_[9] = frame_.angle_deg[9] + 1.0;
    ASSERT_EQ(tick(&wide).action, SafetyAction::proceed) << k;
  }
  // The same duty, the joint moving at a tenth of that: unanswered.
  SafetyAssessment a;
  for (int k = 0; k < 3 * most_ticks() && a.action == SafetyAction::proceed; ++k) {
    frame_.angle_deg[9] += 0.05 * kNoLoad_deg_s * T;
    reference_[9] = frame_.angle_deg[9] + 1.0;
    a = tick(&wide);
  }
  EXPECT_EQ(a.reason, SafetyReason::drive_unresponsive);
}

TEST_F(DriveResponse, TheCountIsLeakyBurstsDoNotTripButAPersistentLagWithGapsDoes) {
  settle();
  const int most = most_ticks();
  duty_[12] = 0.8;
  // Behind for 0.6 s, then on the reference for 1.2 s, again and again: the count rises for the
  // burst (and the window's tail), falls back to zero in the gap, never reaches 1 s.
  for (int cycle = 0; cycle < 5; ++cycle) {
    reference_[12] = 1.0;
    ASSERT_EQ(ticks_until_stop(most * 6 / 10), -1) << cycle;
    reference_[12] = 0.0;
    ASSERT_EQ(ticks_until_stop(most * 12 / 10), -1) << cycle;
  }
  // Behind with a one-tick gap every third tick: a dead drive's reading that an ADC step now
  // and then carries onto the reference. The window's mean stays behind: it trips.
  int ticks = 0;
  SafetyAssessment a;
  for (; ticks < 4 * most && a.action == SafetyAction::proceed; ++ticks) {
    reference_[12] = ticks % 3 == 2 ? 0.0 : 1.0;
    a = tick();
  }
  EXPECT_EQ(a.reason, SafetyReason::drive_unresponsive);
  expect_trips_in_time(ticks - 1);
}

TEST_F(DriveResponse, ARelayAroundTheReferenceIsNoSustainedPush) {
  settle();
  // The published scheme's limit cycle: full ±0.6 duty switching with the error's sign, the
  // joint swinging ±0.5 deg about its reference every 0.1 s. Each tick alone looks like a push
  // with the joint behind; over the window neither the duty nor the lag is sustained.
  const std::size_t alpha4 = column_joint_index(4);
  for (int k = 0; k < 5 * most_ticks(); ++k) {
    const double phase = static_cast<double>(k % 10) / 10.0;
    frame_.angle_deg[alpha4] = 0.5 * std::sin(2.0 * 3.141592653589793 * phase);
    duty_[alpha4] = frame_.angle_deg[alpha4] > 0.0 ? -0.6 : 0.6;
    ASSERT_EQ(tick().action, SafetyAction::proceed) << k;
  }
}

TEST_F(DriveResponse, NothingIsJudgedWithoutPowerOrWithoutACommandAndARestartForgets) {
  settle();
  reference_[20] = 1.0;
  duty_[20] = 0.9;
  driving_ = false;
  EXPECT_EQ(ticks_until_stop(3 * most_ticks()), -1);
  driving_ = true;
  EXPECT_EQ(ticks_until_stop(most_ticks() - 5), -1);
  supervisor_.restart();  // the count starts afresh (and the speed window fills again)
  EXPECT_GT(ticks_until_stop(3 * most_ticks()), most_ticks());
  SafetySupervisor blind(settings_, machine());  // no commanded duty given: never judged
  for (int k = 0; k < 3 * most_ticks(); ++k) {
    ++frame_.sequence;
    frame_.t_s += T;
    ASSERT_EQ(blind.assess(SupervisorInput{frame_, reference_, limit_, health_, T}).action,
              SafetyAction::proceed);
  }
}

// Seeded random cases: a healthy drive (effort below the bound, or the joint within the error
// bound, or pushed the other way) with ADC-like noise on the reading never trips; a dead one
// (effort and lag beyond both bounds) always trips, within the speed window of unresponsive_s.
TEST_F(DriveResponse, RandomHealthyDrivesNeverTripAndRandomDeadOnesAlwaysDo) {
  std::mt19937 random(20261218);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> joint(0, static_cast<int>(kJointCount) - 1);
  const double adc_step = 0.03;
  for (int trial = 0; trial < 60; ++trial) {
    SafetySupervisor s(settings_, machine());
    SensorFrame f;
    JointVector ref = JointVector::Zero();
    JointVector duty = JointVector::Zero();
    const auto j = static_cast<Eigen::Index>(joint(random));
    const bool dead = trial % 2 == 1;
    const double sign = unit(random) < 0.5 ? -1.0 : 1.0;
    double effort = 0.0, lag = 0.0;
    if (dead) {
      effort = settings_.unresponsive_effort + 0.02 + unit(random) * 0.6;
      lag = settings_.unresponsive_error_deg + 2 * adc_step + unit(random) * 2.0;
    } else if (unit(random) < 0.5) {
      effort = unit(random) * (settings_.unresponsive_effort - 0.02);
      lag = unit(random) * 3.0;
    } else {
      effort = settings_.unresponsive_effort + unit(random) * 0.6;
      lag = unit(random) * (settings_.unresponsive_error_deg - 2 * adc_step);
    }
    const int start = 40;
    int stopped = -1;
    for (int k = 0; k < start + 4 * most_ticks() && stopped < 0; ++k) {
      ++f.sequence;
      f.t_s += T;
      // A held joint: its reading dithers within an ADC step around the angle it stays at.
      f.angle_deg.setConstant((k % 2 == 0 ? 1.0 : -1.0) * adc_step * unit(random));
      if (k >= start) {
        ref[j] = sign * lag;
        duty[j] = sign * effort;
      }
      const SafetyAssessment a =
          s.assess(SupervisorInput{f, ref, limit_, health_, T, 0.0, 0, true, nullptr, &duty});
      if (a.action != SafetyAction::proceed) {
        ASSERT_EQ(a.reason, SafetyReason::drive_unresponsive) << describe(a);
        stopped = k - start;
      }
    }
    if (dead) {
      // The reading's dither (an ADC step) cannot carry the lag below the bound: no tick leaks.
      EXPECT_GE(stopped, most_ticks() - 1) << "trial " << trial;
      EXPECT_LE(stopped, most_ticks() + window_ticks() + 1)
          << "trial " << trial << " effort " << effort << " lag " << lag;
    } else {
      EXPECT_EQ(stopped, -1) << "trial " << trial << " effort " << effort << " lag " << lag;
    }
  }
}

}  // namespace
}  // namespace dorsa::engine
