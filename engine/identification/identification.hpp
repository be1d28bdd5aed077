// engine/identification: on-line identification of the patient's trunk impedance (eq. 5) from
// the measured joints and pad forces (docs/force.md, "Identification (eq. 5)").
#pragma once

#include "engine/identification/forgetting_least_squares.hpp"
#include "engine/identification/identification_settings.hpp"
#include "engine/identification/state_variable_filter.hpp"
#include "engine/identification/telemetry_feed.hpp"
#include "engine/identification/trunk_impedance_estimator.hpp"
