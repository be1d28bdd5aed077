// Where the loop sends what happened each tick. The engine knows nothing of files: the app
// connects a sink to the session recorder (sessions/), tests to memory.
#pragma once

#include <cstdint>
#include <string_view>

#include "dsl/plan/joints.hpp"
#include "dsl/plan/pads.hpp"
#include "dsl/plan/posture.hpp"
#include "engine/model/plant.hpp"

namespace dorsa::engine {

/// Loop modes, as recorded (the `mode` column of docs/sessions.md).
enum class LoopMode : std::int32_t {
  run = 0,
  paused = 1,
  stopping = 2,
  stopped = 3,
  restarting = 4,  ///< after a stop, moving from the measured posture back onto the reference
};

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
  PadForces pad_force_N{};
  TrunkPosture planned;
  bool has_truth = false;  ///< simulation: `truth` is the plant's real state
  PlantTruth truth;
};

/// Event kinds of the event log.
enum class LoopEventKind : std::uint8_t {
  start,
  segment,
  pause,
  resume,
  force_hold,
  force_release,
  stop,
  emergency_stop,
  safety_stop,
  fault,
  overrun,
  complete,
  power_off,        ///< the drive is cut (after a stop, a fault or the end)
  restart,          ///< the operator restarted motion after a stop
  restart_refused,  ///< a restart asked for while the stop's cause persists
  attach,           ///< the attach check before the first movement, passed or skipped
  attach_refused,   ///< the attach check failed: the therapy does not start
};

std::string_view event_kind_name(LoopEventKind kind);

class TelemetrySink {
 public:
  virtual ~TelemetrySink() = default;
  /// Called on the control thread every tick: must not block.
  virtual void record(const TickTelemetry& tick) noexcept = 0;
  /// Rare; must not block either.
  virtual void event(double t_s, LoopEventKind kind, std::string_view message) noexcept = 0;
};

}  // namespace dorsa::engine
