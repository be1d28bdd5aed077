// The one check of T when a run is prepared: the controllers were made for a period, the loop
// ticks at it (run_therapy takes it from them), and the plant's sensors must convert exactly once
// a tick, or the loop would read the same conversion twice (a faster T) or skip some (a slower).
#pragma once

#include "dsl/plan/diagnostic.hpp"
#include "engine/control/controller_set.hpp"
#include "engine/model/plant.hpp"

namespace dorsa::engine {

/// Errors when the plant's sample period (Plant::sample_period_s, if it has one) is not the
/// controllers' T; the message names the plant's settings file.
[[nodiscard]] Diagnostics check_control_period(const Plant& plant,
                                               const ControllerSet& controllers);

}  // namespace dorsa::engine
