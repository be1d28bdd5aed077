// Stops and restarts through the real loop, supervisor and controllers on a small exact plant:
// the attach check, a restart from the measured posture after each stop category, and the
// property that no sequence of operator commands makes the reference jump or moves the orthosis
// after a stop without an explicit restart.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "engine/loop/therapy_loop.hpp"
#include "engine/trajectory/reference_trajectory.hpp"
#include "tests/loop/independent_joints_plant.hpp"
#include "tests/loop/loop_test_support.hpp"
#include "tests/loop/trace_sink.hpp"

namespace dorsa::engine::testing {
namespace {

constexpr double T = 0.01;

JointVector link_inertias() {
  JointVector inertia = JointVector::Constant(0.05);
  for (std::size_t j = 0; j < kJointCount; ++j)
    if (is_column_joint(j)) inertia[j] = 0.4;
  return inertia;
}

struct Rig {
  explicit Rig(std::string_view script)
      : plan(plan_of(script, linear_map())),
        references(require(ReferenceTrajectory::build(plan, linear_map()), "references")),
        plant(catalogue_motors(), link_inertias()),
        model(plant.inertia_kg_m2()),
        controllers(controller(kDefaultController, T)),
        supervisor(shipped_safety_settings(), linear_map().limits()) {}

  LoopResult run(const LoopSettings& settings) {
    const LoopParts parts{plan,        references, plant, &plant,  model,
                          controllers, supervisor, sink,  commands};
    return run_therapy(parts, settings);
  }

  Plan plan;
  ReferenceTrajectory references;
  IndependentJointsPlant plant;
  IndependentJointsModel model;
  ControllerSet controllers;
  SafetySupervisor supervisor;
  TraceSink sink;
  OperatorCommands commands;
};

double inf_norm(const JointVector& v) {
  return v.cwiseAbs().maxCoeff();
}

LoopSettings free_orthosis(double await_restart_s = 0.0) {
  LoopSettings settings;
  settings.attach_check = false;
  settings.await_restart_s = await_restart_s;
  return settings;
}

double peak_reference_speed(const ReferenceTrajectory& references) {
  double peak = 0.0;
  ReferenceCursor cursor;
  ReferenceSample sample;
  for (double t = references.start_s(); t <= references.end_s(); t += T / 4) {
    references.at(t, cursor, sample);
    peak = std::max(peak, inf_norm(sample.velocity_deg_s));
  }
  return peak;
}

constexpr std::string_view kMoves = "flexion 10 deg in 4 s\nneutral in 4 s\n";

TEST(AttachCheck, APadWithoutContactRefusesTheStartAndNamesIt) {
  Rig rig(kMoves);
  for (std::size_t p = 0; p < kPadCount; ++p)
    rig.plant.set_pad_force(p, 8.0);
  rig.plant.set_pad_force(3, 0.4);
  LoopSettings settings;  // the attach check is on by default
  const LoopResult result = rig.run(settings);
  EXPECT_EQ(result.outcome, LoopOutcome::refused);
  EXPECT_EQ(result.safety.reason, SafetyReason::not_attached);
  EXPECT_EQ(result.safety.index, 3u);
  const auto refused = rig.sink.events(LoopEventKind::attach_refused);
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_NE(refused[0].message.find("pad 4 (abdomen_right) reads 0.4 N"), std::string::npos)
      << refused[0].message;
  // Nothing moved: no tick ran, and every duty that reached the motors is zero.
  EXPECT_TRUE(rig.sink.ticks().empty());
  for (const auto& a : rig.plant.actuations())
    ASSERT_EQ(inf_norm(a.duty), 0.0);
}

TEST(AttachCheck, AttachedPadsAreTaredAndTheirForcesCountFromThere) {
  Rig rig(kMoves);
  for (std::size_t p = 0; p < kPadCount; ++p)
    rig.plant.set_pad_force(p, 8.0);
  rig.sink.at(1.0, [&] { rig.plant.set_pad_force(2, 8.0 + 45.0); });  // 53 N read, 45 N of f_ext
  rig.sink.at(2.0, [&] { rig.plant.set_pad_force(2, 8.0 + 55.0); });
  rig.sink.at(2.5, [&] { rig.plant.set_pad_force(2, 8.0); });
  const LoopResult result = rig.run(LoopSettings{});
  EXPECT_EQ(result.outcome, LoopOutcome::completed);
  ASSERT_EQ(rig.sink.events(LoopEventKind::attach).size(), 1u);
  const auto holds = rig.sink.events(LoopEventKind::force_hold);
  ASSERT_EQ(holds.size(), 1u);
  EXPECT_NEAR(holds[0].t_s, 2.0 + T, T / 2);
  EXPECT_NE(holds[0].message.find("55.0 N, limit 50.0 N"), std::string::npos) << holds[0].message;
}

/// After a stop, a restart at restart_s: the reference starts exactly at the measured posture,
/// moves smoothly onto the halted plan, and the plan completes.
void expect_restart_from_measured(Rig& rig, const LoopResult& result, double restart_s) {
  EXPECT_EQ(result.outcome, LoopOutcome::completed);
  EXPECT_EQ(result.restarts, 1u);
  const auto restarts = rig.sink.events(LoopEventKind::restart);
  ASSERT_EQ(restarts.size(), 1u);
  EXPECT_NEAR(restarts[0].t_s, restart_s + T, T / 2);
  const auto& ticks = rig.sink.ticks();
  const std::size_t first = rig.sink.tick_at(restart_s + T);
  ASSERT_LT(first, ticks.size());
  EXPECT_EQ(ticks[first].mode, LoopMode::restarting);
  EXPECT_EQ(ticks[first - 1].mode, LoopMode::stopped);
  EXPECT_EQ(inf_norm(ticks[first].reference_deg - ticks[first].measured_deg), 0.0);
  EXPECT_EQ(inf_norm(ticks[first].reference_velocity_deg_s), 0.0);
  const SafetySettings safety = shipped_safety_settings();
  const std::size_t back = rig.sink.tick_at(restart_s + T + safety.restart_ramp_s + 2 * T);
  EXPECT_NE(ticks[back].mode, LoopMode::restarting);
}

TEST(Restart, AfterAProtectiveStopTheOperatorRestartsFromTheMeasuredPosture) {
  Rig rig(kMoves);
  rig.sink.at(1.5, [&] { rig.commands.stop(); });
  rig.sink.at(4.0, [&] { rig.commands.resume(); });
  const LoopResult result = rig.run(free_orthosis(5.0));
  expect_restart_from_measured(rig, result, 4.0);
  EXPECT_EQ(rig.sink.events(LoopEventKind::power_off).size(), 1u);
}

TEST(Restart, AfterAnEmergencyStopTheOrthosisCoastsAndRestartsFromWhereItIs) {
  Rig rig(kMoves);
  rig.sink.at(2.0, [&] { rig.commands.emergency_stop(); });  // at speed
  rig.sink.at(3.5, [&] { rig.commands.resume(); });
  const LoopResult result = rig.run(free_orthosis(5.0));
  expect_restart_from_measured(rig, result, 3.5);
  EXPECT_FALSE(rig.sink.events(LoopEventKind::emergency_stop).empty());
}

TEST(Restart, WithoutARestartTheSessionEndsStoppedAndNothingMoves) {
  Rig rig(kMoves);
  rig.sink.at(2.0, [&] { rig.commands.emergency_stop(); });
  const LoopResult result = rig.run(free_orthosis(3.0));
  EXPECT_EQ(result.outcome, LoopOutcome::stopped);
  EXPECT_TRUE(result.emergency);
  EXPECT_NEAR(result.duration_s, 2.0 + T + 3.0, 2 * T);
  for (const auto& a : rig.plant.actuations()) {
    if (a.t_s > 2.0 + T / 2) {
      ASSERT_EQ(inf_norm(a.duty), 0.0) << a.t_s;
    }
  }
}

enum class Command : int { pause, resume, stop, emergency };

RC_GTEST_PROP(StopRestartProperty,
              NoCommandSequenceMakesTheReferenceJumpOrMovesTheOrthosisAfterAStopWithoutARestart,
              ()) {
  const auto commands = *rc::gen::container<std::vector<std::pair<int, int>>>(
      *rc::gen::inRange<std::size_t>(1, 9),
      rc::gen::pair(rc::gen::inRange(0, 800), rc::gen::inRange(0, 4)));
  Rig rig(kMoves);
  std::vector<double> resume_s;
  for (const auto& [tick, command] : commands) {
    const double t = tick * T;
    switch (static_cast<Command>(command)) {
      case Command::pause:
        rig.sink.at(t, [&] { rig.commands.pause(); });
        break;
      case Command::resume:
        resume_s.push_back(t);
        rig.sink.at(t, [&] { rig.commands.resume(); });
        break;
      case Command::stop:
        rig.sink.at(t, [&] { rig.commands.stop(); });
        break;
      case Command::emergency:
        rig.sink.at(t, [&] { rig.commands.emergency_stop(); });
        break;
    }
  }
  rig.sink.at(9.0, [&] { rig.commands.stop(); });  // every run ends
  const LoopResult result = rig.run(free_orthosis(1.5));
  RC_ASSERT(result.ticks > 0u);

  const auto& ticks = rig.sink.ticks();
  const double step_bound = 1.05 * peak_reference_speed(rig.references) * T + 0.01;
  const auto stopped = [](const TickTelemetry& k) { return k.mode == LoopMode::stopped; };
  for (std::size_t k = 1; k < ticks.size(); ++k) {
    const TickTelemetry& a = ticks[k - 1];
    const TickTelemetry& b = ticks[k];
    if (!stopped(a) && !stopped(b)) {
      // Powered: the reference moves smoothly.
      RC_ASSERT(inf_norm(b.reference_deg - a.reference_deg) <= step_bound);
    }
    if (stopped(b)) {
      RC_ASSERT(inf_norm(b.duty) == 0.0);
    }
    if (stopped(a) && !stopped(b)) {
      // Power comes back only on an explicit restart, and from the measured posture.
      RC_ASSERT(b.mode == LoopMode::restarting);
      RC_ASSERT(inf_norm(b.reference_deg - b.measured_deg) == 0.0);
      bool commanded = false;
      for (const double r : resume_s)
        commanded = commanded || std::abs(b.t_s - (r + T)) < T / 2;
      RC_ASSERT(commanded);
    }
  }
  // Unpowered, the orthosis comes to rest and stays there: nothing drives it.
  for (std::size_t k = 0; k < ticks.size();) {
    if (!stopped(ticks[k])) {
      ++k;
      continue;
    }
    std::size_t end = k;
    while (end < ticks.size() && stopped(ticks[end]))
      ++end;
    const std::size_t settled = k + 30;  // 0.3 s for the braking windings to stop it
    for (std::size_t i = settled; i < end; ++i) {
      RC_ASSERT(inf_norm(ticks[i].truth.angle_deg - ticks[settled].truth.angle_deg) < 0.05);
    }
    k = end;
  }
  for (const auto& a : rig.plant.actuations()) {
    // Every duty that reached the motors came from a powered tick.
    const std::size_t k = rig.sink.tick_at(a.t_s);
    if (k < ticks.size() && stopped(ticks[k]) && std::abs(ticks[k].t_s - a.t_s) < T / 2) {
      RC_ASSERT(inf_norm(a.duty) == 0.0);
    }
  }
}

}  // namespace
}  // namespace dorsa::engine::testing
