// T, the control period (§3.2: 0.01 s on the prototype's microcontrollers): the one place it is
// set. The language refuses segments shorter than one tick; a run's controllers are made for it
// (SimulationSpec::period_s defaults to it) and the loop ticks at the controllers' T; the plant's
// sensors must convert once a tick, which engine/loop/control_period.hpp checks when a run is
// prepared.
#pragma once

namespace dorsa {

inline constexpr double kControlPeriod_s = 0.01;

}  // namespace dorsa
