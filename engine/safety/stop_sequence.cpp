#include "engine/safety/stop_sequence.hpp"

namespace dorsa::engine {

std::string_view supervisor_state_name(SupervisorState state) {
  switch (state) {
    case SupervisorState::running:
      return "running";
    case SupervisorState::stopping:
      return "stopping";
    case SupervisorState::holding:
      return "holding";
    case SupervisorState::power_off:
      return "power_off";
    case SupervisorState::restarting:
      return "restarting";
    case SupervisorState::finished:
      return "finished";
  }
  return "?";
}

void StopSequence::go(SupervisorState to, StopCategory category, StopSequenceOutput& out) {
  out.transition = StopTransition{state_, to, category};
  if (category == StopCategory::category_0 || category == StopCategory::category_1)
    last_category_ = category;
  state_ = to;
}

StopSequenceOutput StopSequence::step(const StopSequenceInput& in) {
  StopSequenceOutput out;
  const bool category_0 = in.operator_emergency || in.verdict == SafetyAction::fault;
  const bool category_1 = in.operator_stop || in.verdict == SafetyAction::stop;

  // Category 0 overrides every state and removes power in this very tick.
  if (category_0 && state_ != SupervisorState::finished) {
    if (state_ != SupervisorState::power_off)
      go(SupervisorState::power_off, StopCategory::category_0, out);
    out.power = false;
    out.halt_now = true;
    return out;
  }
  switch (state_) {
    case SupervisorState::running:
    case SupervisorState::restarting:
      if (category_1) {
        go(SupervisorState::stopping, StopCategory::category_1, out);
        out.decelerate = true;
        break;
      }
      if (state_ == SupervisorState::running && in.plan_finished) {
        go(SupervisorState::finished, StopCategory::none, out);
        out.power = false;
        return out;
      }
      if (state_ == SupervisorState::restarting && in.restart_ramp_done) {
        go(SupervisorState::running, StopCategory::none, out);
        out.resume_plan = true;
      }
      break;
    case SupervisorState::stopping:
      out.decelerate = true;
      if (in.plan_halted) {
        go(SupervisorState::holding, StopCategory::none, out);
        held_since_s_ = in.t_s;
      }
      break;
    case SupervisorState::holding:
      out.decelerate = true;
      if (in.t_s - held_since_s_ >= settings_.protective_hold_s - 1e-9) {
        go(SupervisorState::power_off, StopCategory::none, out);
        out.power = false;
      }
      break;
    case SupervisorState::power_off:
      out.power = false;
      out.halt_now = true;
      if (in.operator_restart && !category_1) {
        go(SupervisorState::restarting, StopCategory::none, out);
        out.power = true;
        out.halt_now = false;
        out.begin_restart = true;
      }
      break;
    case SupervisorState::finished:
      out.power = false;
      break;
  }
  return out;
}

}  // namespace dorsa::engine
