// Where the loop sends what happened each tick. The engine knows nothing of files: the app
// connects a sink to the session recorder (sessions/), tests to memory.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "dsl/plan/control_term.hpp"
#include "dsl/plan/event_kind.hpp"
#include "dsl/plan/joints.hpp"
#include "dsl/plan/loop_mode.hpp"
#include "dsl/plan/pads.hpp"
#include "dsl/plan/posture.hpp"
#include "engine/model/plant.hpp"

namespace dorsa::engine {

/// Loop modes and event kinds are shared with sessions/: defined once, in dsl/plan/loop_mode.hpp
/// and dsl/plan/event_kind.hpp.
using dorsa::LoopMode;
using LoopEventKind = EventKind;

/// One tick, as recorded.
struct TickTelemetry {
  double t_s = 0.0;           ///< session time since the first tick
  double plan_time_s = 0.0;   ///< how far into the plan (slows and halts with pauses and stops)
  std::int32_t segment = -1;  ///< plan segment index, −1 outside the plan
  LoopMode mode = LoopMode::run;
  bool hold = false;  ///< inside a hold segment
  JointVector reference_deg = JointVector::Zero();
  JointVector reference_velocity_deg_s = JointVector::Zero();
  JointVector measured_deg = JointVector::Zero();
  JointVector velocity_estimate_deg_s = JointVector::Zero();
  JointVector duty = JointVector::Zero();
  /// Σ_j |duty| of each part of the law, kControlTerms order (dsl/plan/control_term.hpp).
  PerControlTerm term_duty{};
  PadForces pad_force_N{};
  bool pad_shear_sensed = false;  ///< three-axis cells: the shear columns are readings
  PadForces pad_shear_x_N{};
  PadForces pad_shear_y_N{};
  /// τ_r = Jᵀ f_ext of the nominal model from the tared pad forces (eq. 1), what the controllers'
  /// u_f cancelled this tick; only while the drive is powered (`patient_valid`).
  JointVector patient_N_m = JointVector::Zero();
  bool patient_valid = false;
  TrunkPosture planned;
  TrunkPosture yield;      ///< the force yield's Δ of eq. 4 (docs/force.md); 0 when not yielding
  bool has_truth = false;  ///< simulation: `truth` is the plant's real state
  PlantTruth truth;
};

class TelemetrySink {
 public:
  virtual ~TelemetrySink() = default;
  /// Called on the control thread every tick: must not block.
  virtual void record(const TickTelemetry& tick) noexcept = 0;
  /// Rare; must not block either.
  virtual void event(double t_s, LoopEventKind kind, std::string_view message) noexcept = 0;
  /// The same with structured details, `details_json` a JSON object's text (a movement_abandoned
  /// names its segment, script line and repetition, so that a report can count abandons per
  /// movement). A sink that keeps messages only takes the message.
  virtual void event_with_details(double t_s, LoopEventKind kind, std::string_view message,
                                  std::string_view details_json) noexcept {
    static_cast<void>(details_json);
    event(t_s, kind, message);
  }
};

}  // namespace dorsa::engine
