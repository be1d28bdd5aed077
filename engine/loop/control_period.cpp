#include "engine/loop/control_period.hpp"

#include <cmath>

#include <fmt/format.h>

namespace dorsa::engine {

Diagnostics check_control_period(const Plant& plant, const ControllerSet& controllers) {
  const std::optional<PlantSampling> sampling = plant.sampling();
  const double T = controllers.sample_s();
  if (!sampling) return {};
  // Equal to within float rounding of the two decimal numbers, not a tolerance of timing.
  if (std::abs(sampling->period_s - T) <= 1e-9 * T) return {};
  Diagnostic d;
  d.path = sampling->settings_path;
  d.message = fmt::format(
      "the sensors convert every {} s ([sampling] period_s) but the control period T is {} s "
      "(controller `{}`): the loop reads one new conversion every tick, so the two must be equal",
      sampling->period_s, T, controllers.name());
  return {d};
}

}  // namespace dorsa::engine
