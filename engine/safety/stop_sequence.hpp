// The supervisor's state machine: which stop is in force, when power is removed, and when — only
// on an operator's explicit command — motion may start again (IEC 60204-1 §9.2.2 and §9.2.5.3:
// an emergency stop overrides every mode, and resetting a stop never restarts motion by itself).
// The loop feeds it every tick and does what it says; docs/safety.md draws the states.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "engine/safety/safety_supervisor.hpp"

namespace dorsa::engine {

enum class SupervisorState : std::uint8_t {
  running,     ///< following the plan (perhaps paused or held for force: category 2, powered)
  stopping,    ///< category 1: decelerating along the path, powered
  holding,     ///< category 1: at rest, powered, for protective_hold_s before power goes
  power_off,   ///< no power to the drives (after a stop, a fault or the end); awaiting a restart
  restarting,  ///< powered, moving from the measured posture back onto the halted reference
  finished,    ///< the plan ran to its end; power removed
};

std::string_view supervisor_state_name(SupervisorState state);

/// One tick's inputs. The operator's commands are edges: true in the tick they arrive.
struct StopSequenceInput {
  double t_s = 0.0;
  SafetyAction verdict = SafetyAction::proceed;
  bool operator_stop = false;       ///< controlled stop: category 1
  bool operator_emergency = false;  ///< emergency stop: category 0, overrides every state
  bool operator_restart = false;    ///< the explicit command that alone may restart motion
  bool plan_halted = false;         ///< plan time at a standstill
  bool plan_finished = false;
  bool restart_ramp_done = false;
};

/// What changed in this tick, for the event log.
struct StopTransition {
  SupervisorState from = SupervisorState::running;
  SupervisorState to = SupervisorState::running;
  StopCategory category = StopCategory::none;  ///< of the stop that caused it, if one did
};

struct StopSequenceOutput {
  bool power = true;           ///< the drives may be powered this tick
  bool decelerate = false;     ///< bring plan time to rest within protective_stop_s
  bool halt_now = false;       ///< plan time stops at once (category 0: power is gone anyway)
  bool begin_restart = false;  ///< from the measured posture: reset controllers and supervisor
  bool resume_plan = false;    ///< the restart has reached the reference: plan time may run
  std::optional<StopTransition> transition;
};

class StopSequence {
 public:
  explicit StopSequence(const SafetySettings& settings) : settings_(settings) {}

  StopSequenceOutput step(const StopSequenceInput& input);

  /// Before the first tick: the session begins on the start ramp (start_ramp.hpp), powered, and
  /// the plan runs once the ramp is done, as after a restart; a stop during it stops as there.
  void begin_on_ramp() { state_ = SupervisorState::restarting; }

  [[nodiscard]] SupervisorState state() const { return state_; }
  /// The category of the last stop (none before any).
  [[nodiscard]] StopCategory last_category() const { return last_category_; }
  [[nodiscard]] bool powered() const {
    return state_ != SupervisorState::power_off && state_ != SupervisorState::finished;
  }

 private:
  void go(SupervisorState to, StopCategory category, StopSequenceOutput& out);

  SafetySettings settings_;
  SupervisorState state_ = SupervisorState::running;
  StopCategory last_category_ = StopCategory::none;
  double held_since_s_ = 0.0;
};

}  // namespace dorsa::engine
