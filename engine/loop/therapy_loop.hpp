// The control loop: every T, read the sensors, let the supervisor judge them, evaluate the
// references, differentiate and control, write the duty cycles; the plant moves in between.
// The same loop drives the simulator and the real orthosis (engine/model/plant.hpp).
#pragma once

#include <cstdint>
#include <string>

#include "dsl/plan/outcome.hpp"
#include "dsl/plan/plan.hpp"
#include "engine/control/controller_set.hpp"
#include "engine/loop/operator_commands.hpp"
#include "engine/loop/pacer.hpp"
#include "engine/loop/telemetry_sink.hpp"
#include "engine/model/nominal_model.hpp"
#include "engine/model/plant.hpp"
#include "engine/safety/safety_supervisor.hpp"
#include "engine/trajectory/reference_trajectory.hpp"

namespace dorsa::engine {

struct LoopSettings {
  // No period here: the loop ticks at the T its controllers were made for
  // (ControllerSet::sample_s), so that the two cannot disagree.
  bool realtime = false;  ///< paced by the clock; else as fast as the plant integrates
  /// A pause or a controlled stop slows plan time to a halt over this long (plan_clock.hpp).
  double ramp_s = 1.0;
  /// After a controlled stop has halted, the orthosis is held this long before the drive is cut.
  double hold_before_cut_s = 0.5;
  /// After the drive is cut (end, stop, fault), the loop keeps recording this long: the record
  /// shows the orthosis come to rest.
  double record_after_cut_s = 0.5;
};

/// The loop ends with one of the outcomes marked `from_loop` in dsl/plan/outcome.hpp (completed,
/// stopped, safety_stop, fault), the same values the session records.
using LoopOutcome = Outcome;

struct LoopResult {
  LoopOutcome outcome = LoopOutcome::completed;
  bool emergency = false;    ///< stopped by the emergency stop
  SafetyAssessment safety;   ///< what stopped it, for safety_stop and fault
  double duration_s = 0.0;   ///< session time, ticks × T
  double plan_time_s = 0.0;  ///< how far into the plan it got
  std::uint64_t ticks = 0;
  std::uint64_t saturated_ticks = 0;  ///< ticks in which some motor's supply saturated
  PaceStatistics pace;
};

/// Everything the loop works with, owned elsewhere. `truth` is only for the record (simulation);
/// the controllers never see it.
struct LoopParts {
  const Plan& plan;
  const ReferenceTrajectory& references;
  Plant& plant;
  const SimulatedPlant* truth = nullptr;
  NominalModel& nominal;
  const ControllerSet& controllers;
  SafetySupervisor& supervisor;
  TelemetrySink& sink;
  OperatorCommands& commands;
};

/// Runs one therapy from its first tick to rest. Allocates nothing once started.
LoopResult run_therapy(const LoopParts& parts, const LoopSettings& settings);

}  // namespace dorsa::engine
