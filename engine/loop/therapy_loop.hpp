// The control loop: every T, read the sensors, let the supervisor judge them, evaluate the
// references, differentiate and control, write the duty cycles; the plant moves in between.
// The same loop drives the simulator and the real orthosis (engine/model/plant.hpp).
#pragma once

#include <cstdint>
#include <string>

#include "dsl/plan/outcome.hpp"
#include "dsl/plan/plan.hpp"
#include "engine/control/controller_set.hpp"
#include "engine/force/force_settings.hpp"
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
  /// A pause (category 2) slows plan time to a halt over this long, and a resume brings it back
  /// (plan_clock.hpp). Category 1 stops take the supervisor's protective_stop_s.
  double ramp_s = 1.0;
  /// After the drive is cut (end, stop, fault), the loop keeps recording this long: the record
  /// shows the orthosis come to rest.
  double record_after_cut_s = 0.5;
  /// After a stop, the loop waits this long for the operator's explicit restart (the console);
  /// 0: the session ends with the stop (`dorsa run`).
  double await_restart_s = 0.0;
  /// The attach check before the first movement (every pad in the supervisor's window); false
  /// only for the free orthosis, by an engineer's explicit choice.
  bool attach_check = true;
  /// The start ramp (engine/safety/start_ramp.hpp): an orthosis off the plan's start first ramps
  /// there from its measured posture. False only where the start offset is the point of the run
  /// (`--initial-error`, which exercises the controllers' convergence; docs/safety.md).
  bool start_ramp = true;
};

/// The loop ends with one of the outcomes marked `from_loop` in dsl/plan/outcome.hpp (completed,
/// stopped, safety_stop, fault, link_lost, refused), the same values the session records.
using LoopOutcome = Outcome;

struct LoopResult {
  LoopOutcome outcome = LoopOutcome::completed;
  bool emergency = false;    ///< stopped by the emergency stop
  SafetyAssessment safety;   ///< what stopped it, for safety_stop and fault
  double duration_s = 0.0;   ///< session time, ticks × T
  double plan_time_s = 0.0;  ///< how far into the plan it got
  std::uint64_t ticks = 0;
  std::uint64_t saturated_ticks = 0;  ///< ticks in which some motor's supply saturated
  StopCategory stop_category = StopCategory::none;  ///< of the last stop
  double stop_decided_s = -1.0;                     ///< when the last stop was decided (−1: none)
  double power_off_s = -1.0;                        ///< when the drive was last cut (−1: never)
  std::uint32_t restarts = 0;        ///< motion restarted by the operator after a stop
  std::uint32_t yield_episodes = 0;  ///< times a pad passed the yield threshold (docs/force.md)
  std::uint32_t abandoned = 0;       ///< movements abandoned at the force limit
  double max_yield_deg = 0.0;        ///< the largest posture offset the yield gave way by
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
  /// The map the references were built through: the force yield maps its posture offset to the
  /// joints with its Jacobian, and an abandoned movement returns to neutral through it. None: no
  /// yield (the supervisor's hold is then the only force rule).
  const KinematicMap* map = nullptr;
  /// The hybrid force part's parameters (models/force.toml, docs/force.md); none: no yield.
  const ForceSettings* force = nullptr;
};

/// Runs one therapy from its first tick to rest. Allocates nothing once started.
LoopResult run_therapy(const LoopParts& parts, const LoopSettings& settings);

}  // namespace dorsa::engine
