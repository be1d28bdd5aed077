// The supervisor's state machine on its own: the stop categories of IEC 60204-1, the emergency
// stop's precedence, and that only an explicit restart starts motion again.
#include "engine/safety/stop_sequence.hpp"

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace dorsa::engine {
namespace {

constexpr double T = 0.01;

struct Driver {
  SafetySettings settings;
  StopSequence sequence{settings};
  double t_s = 0.0;
  StopSequenceOutput step(StopSequenceInput in = {}) {
    in.t_s = t_s;
    t_s += T;
    return sequence.step(in);
  }
};

TEST(StopSequence, AProtectiveStopDeceleratesHoldsThenRemovesPower) {
  Driver d;
  StopSequenceOutput out = d.step({.verdict = SafetyAction::stop});
  EXPECT_TRUE(out.power);
  EXPECT_TRUE(out.decelerate);
  ASSERT_TRUE(out.transition);
  EXPECT_EQ(out.transition->category, StopCategory::category_1);
  EXPECT_EQ(d.sequence.state(), SupervisorState::stopping);
  for (int k = 0; k < 10; ++k)  // still decelerating: powered
    ASSERT_TRUE(d.step({.verdict = SafetyAction::proceed}).power);
  out = d.step({.plan_halted = true});
  EXPECT_EQ(d.sequence.state(), SupervisorState::holding);
  EXPECT_TRUE(out.power);
  const int hold = static_cast<int>(std::lround(d.settings.protective_hold_s / T));
  for (int k = 1; k < hold; ++k)
    ASSERT_TRUE(d.step({.plan_halted = true}).power) << k;
  out = d.step({.plan_halted = true});
  EXPECT_FALSE(out.power);
  EXPECT_EQ(d.sequence.state(), SupervisorState::power_off);
  EXPECT_EQ(d.sequence.last_category(), StopCategory::category_1);
}

TEST(StopSequence, Category0RemovesPowerInTheTickItIsDecidedFromAnyState) {
  for (const auto& [name, prepare] :
       std::vector<std::pair<std::string, std::function<void(Driver&)>>>{
           {"running", [](Driver&) {}},
           {"stopping", [](Driver& d) { d.step({.operator_stop = true}); }},
           {"holding",
            [](Driver& d) {
              d.step({.operator_stop = true});
              d.step({.plan_halted = true});
            }},
           {"restarting", [](Driver& d) {
              d.step({.verdict = SafetyAction::fault});
              d.step({.operator_restart = true});
            }}}) {
    for (const bool emergency : {true, false}) {
      Driver d;
      prepare(d);
      const StopSequenceOutput out = emergency ? d.step({.operator_emergency = true})
                                               : d.step({.verdict = SafetyAction::fault});
      EXPECT_FALSE(out.power) << name;
      EXPECT_TRUE(out.halt_now) << name;
      EXPECT_EQ(d.sequence.state(), SupervisorState::power_off) << name;
      EXPECT_EQ(d.sequence.last_category(), StopCategory::category_0) << name;
    }
  }
}

TEST(StopSequence, NothingButAnExplicitRestartRestoresPower) {
  Driver d;
  d.step({.operator_emergency = true});
  // The cause gone, the plan "running", time passing, more stops: power stays off.
  for (int k = 0; k < 1000; ++k)
    ASSERT_FALSE(d.step({.verdict = SafetyAction::proceed, .operator_stop = k % 100 == 0}).power);
  const StopSequenceOutput out = d.step({.operator_restart = true});
  EXPECT_TRUE(out.power);
  EXPECT_TRUE(out.begin_restart);
  EXPECT_EQ(d.sequence.state(), SupervisorState::restarting);
}

TEST(StopSequence, ARestartIsRefusedWhileTheStopsCausePersists) {
  Driver d;
  d.step({.verdict = SafetyAction::fault});
  EXPECT_FALSE(d.step({.verdict = SafetyAction::fault, .operator_restart = true}).power);
  EXPECT_FALSE(d.step({.verdict = SafetyAction::stop, .operator_restart = true}).power);
  EXPECT_EQ(d.sequence.state(), SupervisorState::power_off);
  EXPECT_TRUE(d.step({.verdict = SafetyAction::proceed, .operator_restart = true}).power);
}

TEST(StopSequence, ARestartRejoinsThePlanOnlyOnceItsRampIsDone) {
  Driver d;
  d.step({.verdict = SafetyAction::fault});
  d.step({.operator_restart = true});
  for (int k = 0; k < 100; ++k) {
    const StopSequenceOutput out = d.step({.restart_ramp_done = false});
    ASSERT_TRUE(out.power);
    ASSERT_FALSE(out.resume_plan);
  }
  const StopSequenceOutput out = d.step({.restart_ramp_done = true});
  EXPECT_TRUE(out.resume_plan);
  EXPECT_EQ(d.sequence.state(), SupervisorState::running);
}

TEST(StopSequence, AStopDuringARestartIsAProtectiveStopLikeAnyOther) {
  Driver d;
  d.step({.verdict = SafetyAction::fault});
  d.step({.operator_restart = true});
  const StopSequenceOutput out = d.step({.operator_stop = true});
  EXPECT_TRUE(out.decelerate);
  EXPECT_EQ(d.sequence.state(), SupervisorState::stopping);
}

TEST(StopSequence, TheEndRemovesPowerAndNothingRestartsIt) {
  Driver d;
  EXPECT_FALSE(d.step({.plan_finished = true}).power);
  EXPECT_EQ(d.sequence.state(), SupervisorState::finished);
  EXPECT_FALSE(d.step({.operator_restart = true}).power);
  EXPECT_FALSE(d.step({.operator_emergency = true}).power);
  EXPECT_EQ(d.sequence.state(), SupervisorState::finished);
}

}  // namespace
}  // namespace dorsa::engine
