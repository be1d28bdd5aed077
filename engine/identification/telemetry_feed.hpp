// What the estimator takes from a tick of the control loop (engine/loop/telemetry_sink.hpp): the
// measured joints and τ_r, so that a sink can feed it without the loop knowing of it.
#pragma once

#include "engine/identification/trunk_impedance_estimator.hpp"
#include "engine/loop/telemetry_sink.hpp"

namespace dorsa::engine {

[[nodiscard]] inline IdentificationSample identification_sample(const TickTelemetry& tick) {
  return IdentificationSample{tick.measured_deg, tick.patient_N_m, tick.patient_valid};
}

}  // namespace dorsa::engine
