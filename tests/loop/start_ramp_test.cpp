// The start ramp (engine/safety/start_ramp.hpp) closed-loop on the MuJoCo plant: a session that
// begins with the orthosis away from the plan's start — where a first session on the same plant
// was stopped mid-movement, or displaced beyond the tracking rule — first ramps the reference
// from the measured posture to the start, then runs the plan to its end. Without the ramp the
// same start is a safety stop (so these tests can fail); a posture beyond the bound is refused
// with nothing moved. The ramp's duration and worst tracking error are printed.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "engine/loop/simulation.hpp"
#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "tests/loop/loop_test_support.hpp"
#include "tests/loop/trace_sink.hpp"

namespace dorsa::engine::testing {
namespace {

constexpr std::string_view kScript =
    "therapy \"flexion and return\"\n"
    "flexion 20 deg in 8 s\n"
    "hold 1 s\n"
    "neutral in 8 s\n";

std::unique_ptr<Simulation> simulation(std::string_view body, double initial_error_deg = 0.0) {
  SimulationSpec spec;
  spec.models_dir = models_dir();
  spec.body = std::string(body);
  spec.plant.seed = 5;
  spec.plant.guarding = false;
  spec.initial_error_deg = initial_error_deg;
  return require(Simulation::prepare(plan_of(kScript, pad_map()), pad_map(), spec), "simulation");
}

struct Ramp {
  std::size_t first = 0, end = 0;  ///< ticks [first, end) in mode `starting`
  double duration_s = 0.0;
  double worst_tracking_deg = 0.0;  ///< |measured − reference| on any joint during the ramp
  double largest_step_deg = 0.0;    ///< the reference's largest change in one tick, ramp and join
};

Ramp ramp_of(const TraceSink& trace) {
  Ramp r;
  const std::vector<TickTelemetry>& ticks = trace.ticks();
  while (r.first < ticks.size() && ticks[r.first].mode != LoopMode::starting)
    ++r.first;
  r.end = r.first;
  while (r.end < ticks.size() && ticks[r.end].mode == LoopMode::starting)
    ++r.end;
  r.duration_s = static_cast<double>(r.end - r.first) * 0.01;
  for (std::size_t k = r.first; k < r.end; ++k) {
    r.worst_tracking_deg =
        std::max(r.worst_tracking_deg,
                 (ticks[k].measured_deg - ticks[k].reference_deg).cwiseAbs().maxCoeff());
    if (k + 1 < ticks.size())
      r.largest_step_deg =
          std::max(r.largest_step_deg,
                   (ticks[k + 1].reference_deg - ticks[k].reference_deg).cwiseAbs().maxCoeff());
  }
  return r;
}

/// The ramp's own checks: it starts at the measured posture, ends on the plan's start without a
/// step, the plan clock waits for it, and the plan then runs to its end.
void expect_a_ramp_then_the_plan(const Simulation& sim, const TraceSink& trace,
                                 const LoopResult& result, const char* what) {
  ASSERT_EQ(result.outcome, LoopOutcome::completed) << what << ": " << describe(result.safety);
  ASSERT_EQ(trace.events(LoopEventKind::start_ramp).size(), 1U) << what;
  EXPECT_EQ(trace.events(LoopEventKind::start_ramp)[0].t_s, 0.0);
  EXPECT_TRUE(trace.events(LoopEventKind::safety_stop).empty()) << what;
  const Ramp r = ramp_of(trace);
  const std::vector<TickTelemetry>& ticks = trace.ticks();
  ASSERT_EQ(r.first, 0U) << what << ": the ramp is the session's first movement";
  ASSERT_LT(r.end, ticks.size());
  // From exactly the measured posture …
  EXPECT_LT((ticks[0].reference_deg - ticks[0].measured_deg).cwiseAbs().maxCoeff(), 1e-9) << what;
  // … to exactly the plan's start, which the plan then takes up (no segment, no plan time
  // before).
  ReferenceCursor cursor;
  ReferenceSample start;
  sim.references().at(0.0, cursor, start);
  EXPECT_LT((ticks[r.end - 1].reference_deg - start.position_deg).cwiseAbs().maxCoeff(), 1e-3);
  for (std::size_t k = r.first; k < r.end; ++k) {
    EXPECT_EQ(ticks[k].plan_time_s, 0.0) << what << " tick " << k;
    EXPECT_EQ(ticks[k].segment, -1) << what << " tick " << k;
  }
  EXPECT_EQ(ticks[r.end].mode, LoopMode::run) << what;
  // No step: a minimum-jerk blend moves a joint at most 1.875·Δ/d·T per tick; the join onto the
  // plan (which starts at rest) is smaller still.
  const double distance_deg = (ticks[0].measured_deg - start.position_deg).cwiseAbs().maxCoeff();
  EXPECT_LE(r.largest_step_deg, 1.875 * distance_deg / r.duration_s * 0.01 * 1.01) << what;
  std::fprintf(stderr, "%s: %s\n", what,
               trace.events(LoopEventKind::start_ramp)[0].message.c_str());
  std::fprintf(stderr,
               "%s: start ramp of %.2f deg over %.2f s, worst tracking error during it %.3f deg, "
               "largest reference step %.4f deg/tick\n",
               what, distance_deg, r.duration_s, r.worst_tracking_deg, r.largest_step_deg);
}

// A second session on the same plant, which the first left where an operator stopped it
// mid-flexion: the master-sim between two sessions, in one process.
TEST(StartRamp, ASecondSessionAfterAStopRampsFromWhereTheFirstStoppedAndCompletes) {
  auto sim = simulation("medium");
  OperatorCommands first_commands;
  TraceSink first;
  first.at(4.0, [&] { first_commands.stop(); });
  const LoopResult stopped = sim->run(first, first_commands, LoopSettings{});
  ASSERT_EQ(stopped.outcome, LoopOutcome::stopped) << describe(stopped.safety);
  EXPECT_TRUE(first.events(LoopEventKind::start_ramp).empty()) << "the first starts on its start";

  OperatorCommands commands;
  TraceSink second;
  const LoopResult result = sim->run(second, commands, LoopSettings{});
  expect_a_ramp_then_the_plan(*sim, second, result, "medium, after a stop at 4 s");
  // It was far enough off for a start on the plan to trip the tracking rule.
  const double off_deg =
      (second.ticks()[0].measured_deg - second.ticks()[ramp_of(second).end].reference_deg)
          .cwiseAbs()
          .maxCoeff();
  EXPECT_GT(off_deg, 2.0);
}

// The free orthosis displaced to a posture (flexion 10°, side flexion 4°, rotation 6°, on the map):
// beyond the 5° tracking rule. With the ramp the therapy completes; without it, the first tick
// stops it.
TEST(StartRamp, ADisplacedStartBeyondTheTrackingRuleRampsInsteadOfStopping) {
  constexpr TrunkPosture kDisplaced{10.0, 4.0, 6.0};
  LoopSettings settings;
  settings.attach_check = false;  // the free orthosis's pads touch nothing
  {
    auto sim = simulation("none");
    sim->plant().displace_joints(pad_map().joints_deg(kDisplaced));
    TraceSink trace;
    OperatorCommands commands;
    const LoopResult result = sim->run(trace, commands, settings);
    expect_a_ramp_then_the_plan(*sim, trace, result, "none, displaced to (10, 4, 6) deg");
  }
  {
    auto sim = simulation("none");
    sim->plant().displace_joints(pad_map().joints_deg(kDisplaced));
    TraceSink trace;
    OperatorCommands commands;
    LoopSettings without = settings;
    without.start_ramp = false;
    const LoopResult result = sim->run(trace, commands, without);
    EXPECT_EQ(result.outcome, LoopOutcome::safety_stop);
    EXPECT_EQ(result.safety.reason, SafetyReason::tracking_error) << describe(result.safety);
  }
}

// An arm further off the posture the column reads than start_ramp_max_off_map_deg (moved by
// hand, a strap slipped): refused before the first tick, the drive never powered.
TEST(StartRamp, AnArmFarOffTheMapIsRefusedWithNothingMoved) {
  auto sim = simulation("none");
  const double bound_deg = sim->safety().start_ramp_max_off_map_deg;
  JointVector offset = JointVector::Zero();
  offset[0] = bound_deg + 2.0;  // theta11 alone
  sim->plant().displace_joints(offset);
  const JointVector before = sim->plant().truth().angle_deg;
  TraceSink trace;
  OperatorCommands commands;
  LoopSettings settings;
  settings.attach_check = false;
  const LoopResult result = sim->run(trace, commands, settings);
  EXPECT_EQ(result.outcome, LoopOutcome::refused);
  EXPECT_EQ(result.safety.reason, SafetyReason::start_off_map) << describe(result.safety);
  EXPECT_EQ(result.safety.index, 0U);
  EXPECT_EQ(result.ticks, 0U);
  EXPECT_TRUE(trace.ticks().empty());
  ASSERT_EQ(trace.events(LoopEventKind::start_refused).size(), 1U);
  // A copy: events() returns its list by value.
  const std::string message = trace.events(LoopEventKind::start_refused)[0].message;
  EXPECT_NE(message.find(std::string(kJointNames[0])), std::string::npos) << message;
  EXPECT_NE(message.find("start ramp"), std::string::npos) << message;
  EXPECT_EQ((sim->plant().truth().angle_deg - before).cwiseAbs().maxCoeff(), 0.0);
}

// --initial-error is there to start the controllers off their reference: no ramp hides it.
TEST(StartRamp, AnInitialErrorIsNotRampedAway) {
  auto sim = simulation("none", 3.0);
  TraceSink trace;
  OperatorCommands commands;
  LoopSettings settings;
  settings.attach_check = false;
  sim->run(trace, commands, settings);
  EXPECT_TRUE(trace.events(LoopEventKind::start_ramp).empty());
  ASSERT_FALSE(trace.ticks().empty());
  EXPECT_GT((trace.ticks()[0].measured_deg - trace.ticks()[0].reference_deg).cwiseAbs().maxCoeff(),
            2.5);
  EXPECT_EQ(trace.ticks()[0].mode, LoopMode::run);
}

}  // namespace
}  // namespace dorsa::engine::testing
