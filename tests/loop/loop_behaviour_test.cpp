// The control loop's behaviour (engine/loop/therapy_loop.hpp) on a small exact plant: a plan runs
// to its end; the operator's pause, controlled stop and emergency stop; the supervisor's force
// hold, safety stops and faults; the real-time pace's bookkeeping. The controllers, the
// supervisor and the references are the real ones, from the files of models/; only the plant
// and its nominal model are the test's (tests/loop/independent_joints_plant.hpp).
#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "engine/loop/therapy_loop.hpp"
#include "engine/trajectory/reference_trajectory.hpp"
#include "tests/loop/independent_joints_plant.hpp"
#include "tests/loop/loop_test_support.hpp"
#include "tests/loop/trace_sink.hpp"

namespace dorsa::engine::testing {
namespace {

constexpr double T = 0.01;

/// Each joint's load: a column link and an arm link of the orthosis's order of magnitude.
JointVector link_inertias() {
  JointVector inertia = JointVector::Constant(0.05);
  for (std::size_t j = 0; j < kJointCount; ++j)
    if (is_column_joint(j)) inertia[j] = 0.4;
  return inertia;
}

/// One loop with everything it needs, the plant the test's.
struct Rig {
  explicit Rig(std::string_view script, std::string_view controller_name = kDefaultController)
      : plan(plan_of(script, linear_map())),
        references(require(ReferenceTrajectory::build(plan, linear_map()), "references")),
        plant(catalogue_motors(), link_inertias()),
        model(plant.inertia_kg_m2()),
        controllers(controller(controller_name, T)),
        supervisor(shipped_safety_settings(), linear_map().limits()) {}

  /// This plant has no body: its pads read what a test sets, from 0 N, so the attach check is
  /// off unless a test asks for it.
  LoopResult run(LoopSettings settings = {}) {
    settings.attach_check = check_attach;
    const LoopParts parts{plan,        references, plant, &plant,  model,
                          controllers, supervisor, sink,  commands};
    return run_therapy(parts, settings);
  }

  bool check_attach = false;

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

/// What the drive got from session time t_s on: every duty vector must be zero.
void expect_drive_cut_from(const IndependentJointsPlant& plant, double t_s) {
  std::size_t after = 0;
  for (const auto& a : plant.actuations()) {
    if (a.t_s < t_s - 1e-9) continue;
    ++after;
    ASSERT_EQ(inf_norm(a.duty), 0.0) << "a duty reached the motors at t = " << a.t_s
                                     << " s, after the drive was cut at " << t_s << " s";
  }
  EXPECT_GT(after, 0u) << "nothing reached the motors after " << t_s << " s";
}

/// The ticks from the first at or after t_s to the end are all `stopped` with zero duty.
void expect_stopped_from(const TraceSink& sink, double t_s) {
  const std::size_t first = sink.tick_at(t_s);
  ASSERT_LT(first, sink.ticks().size());
  for (std::size_t k = first; k < sink.ticks().size(); ++k) {
    const TickTelemetry& tick = sink.ticks()[k];
    ASSERT_EQ(tick.mode, LoopMode::stopped) << "t = " << tick.t_s;
    ASSERT_EQ(inf_norm(tick.duty), 0.0) << "t = " << tick.t_s;
  }
}

/// From `from_s` to `to_s` the orthosis stays at `at_deg`: within the twisting terms' dither (on
/// this frictionless plant they switch the speed by about ±1 °/s each tick, a few thousandths of
/// a degree), and without drifting (the mean speed is nil).
void expect_held(const TraceSink& sink, double from_s, double to_s, const JointVector& at_deg) {
  JointVector speed_sum = JointVector::Zero();
  std::size_t n = 0;
  for (std::size_t k = sink.tick_at(from_s); k < sink.tick_at(to_s); ++k, ++n) {
    const TickTelemetry& tick = sink.ticks()[k];
    ASSERT_LT(inf_norm(tick.truth.angle_deg - at_deg), 0.02) << "t = " << tick.t_s;
    speed_sum += tick.truth.velocity_deg_s;
  }
  ASSERT_GT(n, 10u);
  EXPECT_LT(inf_norm(speed_sum / static_cast<double>(n)), 0.1);
}

/// The largest change from one tick to the next of the recorded reference position and velocity.
struct ReferenceSteps {
  double position_deg = 0.0;
  double velocity_deg_s = 0.0;
};
ReferenceSteps largest_reference_steps(const TraceSink& sink, bool powered_only = false) {
  ReferenceSteps steps;
  const auto& ticks = sink.ticks();
  for (std::size_t k = 1; k < ticks.size(); ++k) {
    // Without power nothing is commanded: the reference shows where the orthosis is.
    if (powered_only &&
        (ticks[k].mode == LoopMode::stopped || ticks[k - 1].mode == LoopMode::stopped))
      continue;
    steps.position_deg =
        std::max(steps.position_deg, inf_norm(ticks[k].reference_deg - ticks[k - 1].reference_deg));
    steps.velocity_deg_s = std::max(
        steps.velocity_deg_s,
        inf_norm(ticks[k].reference_velocity_deg_s - ticks[k - 1].reference_velocity_deg_s));
  }
  return steps;
}

ReferenceSteps largest_powered_reference_steps(const TraceSink& sink) {
  return largest_reference_steps(sink, true);
}

/// What a smooth slow-down allows per tick: the plan's own θ̈*·T plus θ̇*·ṙ·T with the
/// smoothstep's steepest ṙ = 1.5/ramp (plan_clock.hpp); the position at most θ̇*·T.
ReferenceSteps smooth_bounds(const ReferenceTrajectory& references, double ramp_s) {
  double max_velocity = 0.0, max_acceleration = 0.0;
  ReferenceCursor cursor;
  ReferenceSample sample;
  for (double t = references.start_s(); t <= references.end_s(); t += T / 4) {
    references.at(t, cursor, sample);
    max_velocity = std::max(max_velocity, inf_norm(sample.velocity_deg_s));
    max_acceleration = std::max(max_acceleration, inf_norm(sample.acceleration_deg_s2));
  }
  return {1.01 * max_velocity * T, 1.1 * (max_acceleration + max_velocity * 1.5 / ramp_s) * T};
}

/// The tail after the drive is cut, the cut tick included.
double tail_s(const LoopSettings& settings = {}) {
  return settings.record_after_cut_s;
}

constexpr std::string_view kTwoMoves =
    "therapy \"two moves\"\n"
    "flexion 10 deg in 4 s\n"
    "hold 1 s\n"
    "rotation left 10 deg in 4 s\n"
    "neutral in 4 s\n";

TEST(LoopBehaviour, APlanRunsToItsEndAndTheDriveIsCut) {
  Rig rig(kTwoMoves);
  const LoopResult result = rig.run();
  const double plan_s = rig.plan.duration_s();
  ASSERT_DOUBLE_EQ(plan_s, 13.0);

  EXPECT_EQ(result.outcome, LoopOutcome::completed);
  EXPECT_FALSE(result.emergency);
  EXPECT_DOUBLE_EQ(result.plan_time_s, rig.references.end_s());
  EXPECT_NEAR(result.duration_s, plan_s + tail_s(), 2 * T);
  EXPECT_DOUBLE_EQ(result.duration_s, static_cast<double>(result.ticks) * T);
  EXPECT_EQ(rig.sink.ticks().size(), result.ticks);
  EXPECT_EQ(result.saturated_ticks, 0u);
  // Fast mode: the pace counts ticks but never sleeps or overruns.
  EXPECT_EQ(result.pace.ticks, result.ticks);
  EXPECT_EQ(result.pace.overruns, 0u);
  EXPECT_EQ(result.pace.max_jitter_s, 0.0);

  // Events: start, attach, the four segments in order, complete; nothing else.
  const auto& events = rig.sink.events();
  ASSERT_EQ(events.size(), 7u);
  EXPECT_EQ(events.front().kind, LoopEventKind::start);
  EXPECT_EQ(events[1].kind, LoopEventKind::attach);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& e = events[2 + i];
    EXPECT_EQ(e.kind, LoopEventKind::segment);
    // Plan time is a sum of ticks: a segment's start may be seen one tick late.
    EXPECT_NEAR(e.t_s, rig.plan.segments[i].start_s, 1.5 * T) << i;
    EXPECT_EQ(e.message.rfind("segment " + std::to_string(i + 1) + " (line " +
                                  std::to_string(rig.plan.segments[i].source.line) + ")",
                              0),
              0u)
        << e.message;
  }
  const auto& complete = events.back();
  EXPECT_EQ(complete.kind, LoopEventKind::complete);
  EXPECT_NEAR(complete.t_s, plan_s, 1.5 * T);

  // After the end: the record shows the orthosis at rest, the drive cut.
  expect_stopped_from(rig.sink, complete.t_s);
  expect_drive_cut_from(rig.plant, complete.t_s);
  EXPECT_LT(inf_norm(rig.plant.truth().velocity_deg_s), 0.05);
  // Before the end the loop ran and recorded the segments and the truth.
  const TickTelemetry& mid = rig.sink.ticks()[rig.sink.tick_at(2.0)];
  EXPECT_EQ(mid.mode, LoopMode::run);
  EXPECT_EQ(mid.segment, 0);
  EXPECT_FALSE(mid.hold);
  EXPECT_TRUE(mid.has_truth);
  EXPECT_TRUE(rig.sink.ticks()[rig.sink.tick_at(4.5)].hold);
  EXPECT_EQ(rig.sink.ticks()[rig.sink.tick_at(4.5)].segment, 1);
  EXPECT_EQ(rig.sink.figures().last().segment, -1);
  // The nominal model is evaluated in every tick that controls, at nothing else.
  EXPECT_EQ(rig.model.evaluations(), rig.sink.tick_at(complete.t_s));
  // An exact plant with an exact model: the controllers track it closely.
  EXPECT_LT(rig.sink.figures().max_error_deg(), 0.05);
  EXPECT_GT(rig.sink.figures().settled_ticks(), 700u);
}

TEST(LoopBehaviour, APauseSlowsThePlanToAHaltWithoutAJumpAndResumes) {
  Rig rig("flexion 10 deg in 6 s\nneutral in 6 s\n");
  constexpr double pause_s = 2.0, resume_s = 5.0;  // the pause comes at nearly peak speed
  rig.sink.at(pause_s, [&] { rig.commands.pause(); });
  rig.sink.at(resume_s, [&] { rig.commands.resume(); });
  const LoopSettings settings;
  const LoopResult result = rig.run(settings);

  EXPECT_EQ(result.outcome, LoopOutcome::completed);
  // A pause costs exactly its length: the ramps lose ramp_s/2 of plan time each way and the
  // halt the rest (plan_clock.hpp).
  EXPECT_NEAR(result.duration_s, rig.plan.duration_s() + (resume_s - pause_s) + tail_s(), 3 * T);

  const auto pauses = rig.sink.events(LoopEventKind::pause);
  const auto resumes = rig.sink.events(LoopEventKind::resume);
  ASSERT_EQ(pauses.size(), 1u);
  ASSERT_EQ(resumes.size(), 1u);
  EXPECT_NEAR(pauses[0].t_s, pause_s + T, T / 2);
  EXPECT_NEAR(resumes[0].t_s, resume_s + T, T / 2);

  const auto& ticks = rig.sink.ticks();
  EXPECT_EQ(ticks[rig.sink.tick_at(pause_s)].mode, LoopMode::run);
  for (std::size_t k = rig.sink.tick_at(pause_s + T);
       k < rig.sink.tick_at(resume_s + T + settings.ramp_s); ++k)
    ASSERT_EQ(ticks[k].mode, LoopMode::paused) << "t = " << ticks[k].t_s;
  EXPECT_EQ(ticks[rig.sink.tick_at(resume_s + settings.ramp_s + 3 * T)].mode, LoopMode::run);

  // Halted: plan time stands still (the reference does not move) and the velocity is zero.
  const JointVector halted_at =
      ticks[rig.sink.tick_at(pause_s + T + settings.ramp_s)].reference_deg;
  EXPECT_GT(inf_norm(halted_at), 1.0);
  for (std::size_t k = rig.sink.tick_at(pause_s + T + settings.ramp_s);
       k <= rig.sink.tick_at(resume_s); ++k) {
    ASSERT_EQ(inf_norm(ticks[k].reference_deg - halted_at), 0.0) << "t = " << ticks[k].t_s;
    ASSERT_EQ(inf_norm(ticks[k].reference_velocity_deg_s), 0.0) << "t = " << ticks[k].t_s;
  }
  // The orthosis came to rest with the reference and was held there under control.
  expect_held(rig.sink, resume_s - 1.0, resume_s, halted_at);

  // Smooth: no step of the reference larger than the slowed plan itself allows.
  const ReferenceSteps steps = largest_powered_reference_steps(rig.sink);
  const ReferenceSteps bounds = smooth_bounds(rig.references, settings.ramp_s);
  EXPECT_LE(steps.position_deg, bounds.position_deg);
  EXPECT_LE(steps.velocity_deg_s, bounds.velocity_deg_s);
}

TEST(LoopBehaviour, AControlledStopSlowsToRestAlongThePathThenCutsTheDrive) {
  Rig rig("flexion 10 deg in 6 s\nhold 2 s\nneutral in 6 s\n");
  constexpr double stop_s = 2.5;
  rig.sink.at(stop_s, [&] { rig.commands.stop(); });
  const LoopSettings settings;
  const LoopResult result = rig.run(settings);
  const SafetySettings safety = shipped_safety_settings();

  EXPECT_EQ(result.outcome, LoopOutcome::stopped);
  EXPECT_FALSE(result.emergency);
  EXPECT_EQ(result.stop_category, StopCategory::category_1);
  // Half a stop ramp of plan time after the request: stopped along the first movement's path.
  EXPECT_NEAR(result.plan_time_s, stop_s + T + safety.protective_stop_s / 2, 2 * T);

  const auto stops = rig.sink.events(LoopEventKind::stop);
  ASSERT_EQ(stops.size(), 1u);  // "slowing to rest", then power_off: "at rest: drive cut"
  EXPECT_NEAR(stops[0].t_s, stop_s + T, T / 2);
  const auto cuts = rig.sink.events(LoopEventKind::power_off);
  ASSERT_EQ(cuts.size(), 1u);
  const double cut_s = cuts[0].t_s;
  // Category 1 within its stated time: at rest after protective_stop_s, power off after the hold.
  EXPECT_NEAR(cut_s, stop_s + T + safety.protective_stop_s + safety.protective_hold_s, 3 * T);
  EXPECT_NEAR(result.power_off_s, cut_s, 1e-9);
  EXPECT_NEAR(result.duration_s, cut_s + tail_s(settings), 1.5 * T);
  EXPECT_FALSE(rig.sink.figures().has_event(LoopEventKind::complete));

  const auto& ticks = rig.sink.ticks();
  for (std::size_t k = rig.sink.tick_at(stop_s + T); k < rig.sink.tick_at(cut_s); ++k)
    ASSERT_EQ(ticks[k].mode, LoopMode::stopping) << "t = " << ticks[k].t_s;
  expect_stopped_from(rig.sink, cut_s);
  expect_drive_cut_from(rig.plant, cut_s);

  // Before the cut the orthosis is at rest where the reference stopped, inside the first
  // movement; after it, it stays there.
  const TickTelemetry& at_cut = ticks[rig.sink.tick_at(cut_s) - 1];
  expect_held(rig.sink, cut_s - safety.protective_hold_s + 0.1, cut_s, at_cut.reference_deg);
  EXPECT_LT(inf_norm(rig.plant.truth().angle_deg - at_cut.reference_deg), 0.05);
  EXPECT_EQ(at_cut.segment, 0);
  const JointVector goal = rig.references.segment_end_deg(0);
  EXPECT_GT(inf_norm(at_cut.reference_deg), 0.2 * inf_norm(goal));
  EXPECT_LT(inf_norm(at_cut.reference_deg), 0.9 * inf_norm(goal));

  const ReferenceSteps steps = largest_powered_reference_steps(rig.sink);
  const ReferenceSteps bounds = smooth_bounds(rig.references, safety.protective_stop_s);
  EXPECT_LE(steps.position_deg, bounds.position_deg);
  EXPECT_LE(steps.velocity_deg_s, bounds.velocity_deg_s);
}

TEST(LoopBehaviour, AnEmergencyStopCutsTheDriveInTheNextTick) {
  Rig rig("flexion 10 deg in 6 s\nneutral in 6 s\n");
  constexpr double request_s = 2.5;  // at speed: the drive is working
  rig.sink.at(request_s, [&] { rig.commands.emergency_stop(); });
  const LoopResult result = rig.run();

  EXPECT_EQ(result.outcome, LoopOutcome::stopped);
  EXPECT_TRUE(result.emergency);
  const auto emergencies = rig.sink.events(LoopEventKind::emergency_stop);
  ASSERT_EQ(emergencies.size(), 1u);
  EXPECT_NEAR(emergencies[0].t_s, request_s + T, T / 2);  // ≤ T after the request

  const auto& ticks = rig.sink.ticks();
  EXPECT_GT(inf_norm(ticks[rig.sink.tick_at(request_s)].duty), 0.0);
  expect_stopped_from(rig.sink, request_s + T);
  expect_drive_cut_from(rig.plant, request_s + T);
  EXPECT_NEAR(result.duration_s, request_s + T + tail_s(), 1.5 * T);
  EXPECT_FALSE(rig.sink.figures().has_event(LoopEventKind::complete));
}

TEST(LoopBehaviour, APadForceAboveItsLimitHoldsThePlanUntilItFallsBelowTheResumeShare) {
  Rig rig("flexion 10 deg in 6 s\nneutral in 6 s\n");  // default limit 50 N, resume below 40 N
  rig.sink.at(2.0, [&] { rig.plant.set_pad_force(2, 60.0); });
  rig.sink.at(3.0, [&] { rig.plant.set_pad_force(2, 45.0); });  // below the limit, above 80 %
  rig.sink.at(4.0, [&] { rig.plant.set_pad_force(2, 10.0); });
  const LoopSettings settings;
  const LoopResult result = rig.run(settings);

  EXPECT_EQ(result.outcome, LoopOutcome::completed);
  const auto holds = rig.sink.events(LoopEventKind::force_hold);
  const auto releases = rig.sink.events(LoopEventKind::force_release);
  ASSERT_EQ(holds.size(), 1u);
  ASSERT_EQ(releases.size(), 1u);
  EXPECT_NEAR(holds[0].t_s, 2.0 + T, T / 2);
  EXPECT_NE(holds[0].message.find("pad 3 (abdomen_left) 60.0 N, limit 50.0 N"), std::string::npos)
      << holds[0].message;
  EXPECT_NEAR(releases[0].t_s, 4.0 + T, T / 2);  // hysteresis: 45 N did not release it
  EXPECT_NEAR(result.duration_s, rig.plan.duration_s() + 2.0 + tail_s(), 3 * T);

  const auto& ticks = rig.sink.ticks();
  for (std::size_t k = rig.sink.tick_at(2.0 + T); k < rig.sink.tick_at(4.0 + T + settings.ramp_s);
       ++k)
    ASSERT_EQ(ticks[k].mode, LoopMode::paused) << "t = " << ticks[k].t_s;
  const ReferenceSteps steps = largest_powered_reference_steps(rig.sink);
  EXPECT_LE(steps.velocity_deg_s, smooth_bounds(rig.references, settings.ramp_s).velocity_deg_s);
}

TEST(LoopBehaviour, TheScriptsOwnForceLimitIsTheOneHeld) {
  Rig rig("force limit 30 N\nflexion 10 deg in 6 s\nneutral in 6 s\n");
  rig.sink.at(1.0, [&] { rig.plant.set_pad_force(0, 35.0); });
  rig.sink.at(1.5, [&] { rig.plant.set_pad_force(0, 0.0); });
  EXPECT_EQ(rig.run().outcome, LoopOutcome::completed);
  const auto holds = rig.sink.events(LoopEventKind::force_hold);
  ASSERT_EQ(holds.size(), 1u);
  EXPECT_NE(holds[0].message.find("limit 30.0 N"), std::string::npos) << holds[0].message;
  EXPECT_EQ(rig.sink.events(LoopEventKind::force_release).size(), 1u);
}

/// A category 1 stop decided at decided_s: decelerating (powered) within protective_stop_s (at
/// once if the plan was already held), held protective_hold_s, then the drive cut; the record
/// goes on for the tail.
void expect_protective_stop(Rig& rig, const LoopResult& result, double decided_s) {
  const SafetySettings safety = shipped_safety_settings();
  EXPECT_EQ(result.stop_category, StopCategory::category_1);
  EXPECT_NEAR(result.stop_decided_s, decided_s, T / 2);
  const auto cuts = rig.sink.events(LoopEventKind::power_off);
  ASSERT_EQ(cuts.size(), 1u);
  EXPECT_GE(cuts[0].t_s, decided_s + safety.protective_hold_s - T / 2);
  EXPECT_LE(cuts[0].t_s, decided_s + safety.protective_stop_s + safety.protective_hold_s + 3 * T);
  const auto& ticks = rig.sink.ticks();
  for (std::size_t k = rig.sink.tick_at(decided_s); k < rig.sink.tick_at(cuts[0].t_s); ++k)
    ASSERT_EQ(ticks[k].mode, LoopMode::stopping) << "t = " << ticks[k].t_s;
  expect_stopped_from(rig.sink, cuts[0].t_s);
  expect_drive_cut_from(rig.plant, cuts[0].t_s);
  EXPECT_NEAR(result.duration_s, cuts[0].t_s + tail_s(), 1.5 * T);
}

TEST(LoopBehaviour, AForceHoldThatLastsTooLongStopsTheTherapy) {
  Rig rig("flexion 10 deg in 6 s\nneutral in 6 s\n");
  rig.sink.at(1.0, [&] { rig.plant.set_pad_force(4, 55.0); });
  const LoopResult result = rig.run();
  const SafetySettings safety = shipped_safety_settings();

  EXPECT_EQ(result.outcome, LoopOutcome::safety_stop);
  EXPECT_EQ(result.safety.reason, SafetyReason::force_hold_expired);
  EXPECT_EQ(result.safety.index, 4u);
  const auto stops = rig.sink.events(LoopEventKind::safety_stop);
  ASSERT_EQ(stops.size(), 1u);
  EXPECT_NEAR(stops[0].t_s, 1.0 + T + safety.max_force_hold_s, 2 * T);
  // Why it stopped below the limit it held at: the hold did not relieve the pad.
  EXPECT_NE(stops[0].message.find("pad 5 (hip_left) still 55.0 N after 10.0 s of force hold; the "
                                  "therapy resumes only once every pad is below"),
            std::string::npos)
      << stops[0].message;
  EXPECT_NE(stops[0].message.find("category 1 protective stop (force_hold_expired)"),
            std::string::npos)
      << stops[0].message;
  expect_protective_stop(rig, result, stops[0].t_s);
}

TEST(LoopBehaviour, APadForceFarAboveItsLimitStopsTheTherapyAtOnce) {
  Rig rig("flexion 10 deg in 6 s\nneutral in 6 s\n");
  rig.sink.at(2.0, [&] { rig.plant.set_pad_force(5, -80.0); });  // a strap pulling counts too
  const LoopResult result = rig.run();

  EXPECT_EQ(result.outcome, LoopOutcome::safety_stop);
  EXPECT_FALSE(result.emergency);
  EXPECT_EQ(result.safety.action, SafetyAction::stop);
  EXPECT_EQ(result.safety.reason, SafetyReason::pad_force);
  EXPECT_EQ(result.safety.index, 5u);
  EXPECT_DOUBLE_EQ(result.safety.value, 80.0);
  const auto stops = rig.sink.events(LoopEventKind::safety_stop);
  ASSERT_EQ(stops.size(), 1u);
  EXPECT_NEAR(stops[0].t_s, 2.0 + T, T / 2);
  EXPECT_NE(stops[0].message.find("pad 6 (hip_right)"), std::string::npos) << stops[0].message;
  expect_protective_stop(rig, result, 2.0 + T);
}

TEST(LoopBehaviour, ABlockedJointWithANoiseFreeSensorIsCaughtAsStuckLongBeforeItsErrorBound) {
  // This plant's sensors have no noise: a blocked joint's reading does not change at all, which
  // is what a stuck potentiometer does. Either way the joint cannot be controlled: category 0,
  // once the reference has moved stuck_travel_deg (a 5 deg tracking error would take longer).
  Rig rig("rotation left 15 deg in 6 s\nneutral in 6 s\n");  // alpha5 turns 1° per degree
  const std::size_t alpha5 = column_joint_index(5);
  rig.plant.block_joint(alpha5);
  const LoopResult result = rig.run();
  const SafetySettings safety = shipped_safety_settings();

  EXPECT_EQ(result.outcome, LoopOutcome::fault);
  EXPECT_EQ(result.safety.reason, SafetyReason::sensor_stuck);
  EXPECT_EQ(result.safety.index, alpha5);
  EXPECT_GT(result.safety.value, safety.stuck_travel_deg);
  EXPECT_LT(result.safety.value, safety.stuck_travel_deg + 0.1);  // caught as it crossed
  const auto faults = rig.sink.events(LoopEventKind::fault);
  ASSERT_EQ(faults.size(), 1u);
  EXPECT_NE(faults[0].message.find("alpha5"), std::string::npos) << faults[0].message;
  expect_stopped_from(rig.sink, faults[0].t_s);
  expect_drive_cut_from(rig.plant, faults[0].t_s);
}

TEST(LoopBehaviour, ABlockedJointWhoseSensorFlickersTripsTheTrackingErrorStop) {
  Rig rig("rotation left 15 deg in 6 s\nneutral in 6 s\n");
  constexpr std::size_t alpha5 = column_joint_index(5);
  rig.plant.block_joint(alpha5);
  // One ADC step of flicker every few ticks, as a live potentiometer's noise gives.
  for (int k = 0; k < 1200; k += 3)
    rig.sink.at(k * T, [&rig, k] { rig.plant.offset_reading(alpha5, (k / 3) % 2 ? 0.1 : 0.0); });
  const LoopResult result = rig.run();
  const SafetySettings safety = shipped_safety_settings();

  EXPECT_EQ(result.outcome, LoopOutcome::safety_stop);
  EXPECT_EQ(result.safety.reason, SafetyReason::tracking_error);
  EXPECT_EQ(result.safety.index, alpha5);
  EXPECT_GT(result.safety.value, safety.max_tracking_error_deg);
  EXPECT_LT(result.safety.value, safety.max_tracking_error_deg + 0.5);  // caught as it crossed
  const auto stops = rig.sink.events(LoopEventKind::safety_stop);
  ASSERT_EQ(stops.size(), 1u);
  EXPECT_NE(stops[0].message.find("alpha5"), std::string::npos) << stops[0].message;
  EXPECT_LT(stops[0].t_s, 6.0);
  expect_protective_stop(rig, result, stops[0].t_s);
}

/// A fault: the drive cut in the tick that finds it, the outcome `fault`, the reason given.
void expect_fault(Rig& rig, const LoopResult& result, SafetyReason reason, double found_s) {
  EXPECT_EQ(result.outcome, LoopOutcome::fault);
  EXPECT_EQ(result.safety.action, SafetyAction::fault);
  EXPECT_EQ(result.safety.reason, reason);
  const auto faults = rig.sink.events(LoopEventKind::fault);
  ASSERT_EQ(faults.size(), 1u);
  EXPECT_NEAR(faults[0].t_s, found_s, T / 2);
  expect_stopped_from(rig.sink, found_s);
  expect_drive_cut_from(rig.plant, found_s);
  EXPECT_NEAR(result.duration_s, found_s + tail_s(), 1.5 * T);
}

TEST(LoopBehaviour, StaleSensorFramesAreAFault) {
  Rig rig("flexion 10 deg in 6 s\nneutral in 6 s\n");
  rig.sink.at(2.0, [&] { rig.plant.freeze_sensors(); });
  const LoopResult result = rig.run();
  const SafetySettings safety = shipped_safety_settings();
  // The frame of 2.00 s repeats from 2.01 s on; one more than max_stale_frames repeats is a fault.
  expect_fault(rig, result, SafetyReason::stale_sensors,
               2.0 + static_cast<double>(safety.max_stale_frames + 1) * T);
}

TEST(LoopBehaviour, AReadingThatIsNoNumberIsAFault) {
  Rig rig("flexion 10 deg in 6 s\nneutral in 6 s\n");
  rig.sink.at(2.0, [&] { rig.plant.corrupt_reading(13); });
  const LoopResult result = rig.run();
  expect_fault(rig, result, SafetyReason::invalid_reading, 2.0 + T);
  EXPECT_EQ(result.safety.index, 13u);
  EXPECT_NE(rig.sink.events(LoopEventKind::fault)[0].message.find(kJointNames[13]),
            std::string::npos);
}

TEST(LoopBehaviour, APlantFaultIsAFaultAndItsDetailReachesTheEventLog) {
  Rig rig("flexion 10 deg in 6 s\nneutral in 6 s\n");
  rig.sink.at(3.0, [&] { rig.plant.report_fault(PlantFault::motor, "driver 7: over-current"); });
  const LoopResult result = rig.run();
  expect_fault(rig, result, SafetyReason::plant_fault, 3.0 + T);
  const std::string message = rig.sink.events(LoopEventKind::fault)[0].message;
  EXPECT_NE(message.find("driver 7: over-current"), std::string::npos) << message;
}

TEST(LoopBehaviour, RealTimePaceTakesThePlansDurationAndKeepsItsBooks) {
  Rig rig("flexion 5 deg in 2 s\n");
  LoopSettings settings;
  settings.realtime = true;
  const auto start = std::chrono::steady_clock::now();
  const LoopResult result = rig.run(settings);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  EXPECT_EQ(result.outcome, LoopOutcome::completed);
  EXPECT_NEAR(result.duration_s, 2.0 + tail_s(settings), 2 * T);
  // Paced by the clock: it cannot run ahead of it (a loose bound: never a timing test).
  EXPECT_GE(wall_s, 0.9 * result.duration_s);
  const PaceStatistics& pace = result.pace;
  EXPECT_EQ(pace.ticks, result.ticks);
  EXPECT_TRUE(std::isfinite(pace.max_jitter_s) && std::isfinite(pace.mean_jitter_s));
  EXPECT_LE(pace.mean_jitter_s, pace.max_jitter_s);
  EXPECT_TRUE(std::isfinite(pace.max_work_s));
  EXPECT_GT(pace.max_work_s, 0.0);
  EXPECT_LE(pace.overruns, pace.ticks);
  // Every overrun is in the event log, once.
  EXPECT_EQ(rig.sink.events(LoopEventKind::overrun).size(), pace.overruns);
  EXPECT_NE(rig.sink.events().front().message.find("real time"), std::string::npos);
}

TEST(LoopBehaviour, AnOperatorOnAnotherThreadStopsARealTimeTherapy) {
  Rig rig("flexion 10 deg in 6 s\nneutral in 6 s\n");
  LoopSettings settings;
  settings.realtime = true;
  std::thread console([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    rig.commands.stop();
  });
  const LoopResult result = rig.run(settings);
  console.join();

  EXPECT_EQ(result.outcome, LoopOutcome::stopped);
  EXPECT_LT(result.plan_time_s, rig.references.end_s());
  ASSERT_EQ(rig.sink.events(LoopEventKind::stop).size(), 1u);
  const auto cuts = rig.sink.events(LoopEventKind::power_off);
  ASSERT_EQ(cuts.size(), 1u);
  expect_drive_cut_from(rig.plant, cuts[0].t_s);
}

TEST(Pacer, ATickThatOverrunsIsCountedAndTheNextOnesWakeLate) {
  // T = 20 ms; tick 0's work takes at least 50 ms (a sleep lasts at least what it is asked), so
  // tick 0 ends past tick 1's deadline (20 ms) and tick 1, woken at ≥ 50 ms, ends past tick 2's
  // (40 ms): two overruns at least, and tick 1 woke ≥ 30 ms late, tick 2 ≥ 10 ms. Lower bounds
  // only, so a loaded machine cannot fail it; a pacer that mismeasures lateness or overruns does.
  Pacer pacer(0.02, true);
  pacer.start();
  pacer.wait_for_next_tick();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  pacer.end_of_work();
  EXPECT_EQ(pacer.statistics().overruns, 1u);
  EXPECT_GE(pacer.statistics().last_work_s, 0.05);
  for (int k = 1; k <= 3; ++k) {
    pacer.wait_for_next_tick();
    pacer.end_of_work();
  }
  const PaceStatistics& s = pacer.statistics();
  EXPECT_EQ(s.ticks, 4u);
  EXPECT_GE(s.overruns, 2u);
  EXPECT_GE(s.max_jitter_s, 0.03);
  EXPECT_GE(s.mean_jitter_s, (0.03 + 0.01) / 4.0);
  EXPECT_GE(s.max_work_s, 0.05);
}

TEST(Pacer, NotRealTimeItNeverSleepsNorCountsLateness) {
  Pacer pacer(10.0, false);  // a 10 s period: sleeping even once would take 10 s
  pacer.start();
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < 5; ++k) {
    pacer.wait_for_next_tick();
    pacer.end_of_work();
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  EXPECT_EQ(pacer.statistics().ticks, 5u);
  EXPECT_EQ(pacer.statistics().max_jitter_s, 0.0);
  EXPECT_EQ(pacer.statistics().overruns, 0u);
}

}  // namespace
}  // namespace dorsa::engine::testing
