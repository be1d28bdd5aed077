#include "engine/control/controller_set.hpp"

#include <cmath>
#include <utility>

#include <fmt/format.h>

namespace dorsa::engine {
namespace {

template <std::size_t... I>
std::array<JointController, kJointCount> make_joints(const ControllerSettings& settings,
                                                     const ControllerSet::Motors& motors,
                                                     const ControllerSet::Sensors& sensors,
                                                     double sample_s, std::index_sequence<I...>) {
  return {JointController(settings.joints[I], motors[I], sample_s, sensors[I])...};
}

Diagnostic error(const ControllerSettings& settings, std::string message) {
  Diagnostic d;
  d.path = settings.name;
  d.message = std::move(message);
  return d;
}

}  // namespace

Result<ControllerSet> ControllerSet::create(ControllerSettings settings, const Motors& motors,
                                            double sample_s, const Sensors& sensors) {
  Diagnostics errors;
  if (!(std::isfinite(sample_s) && sample_s > 0.0))
    errors.push_back(
        error(settings, fmt::format("the sample time must be > 0 s, not {}", sample_s)));
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const DcMotor& m = motors[i];
    const auto positive = [&](double value, std::string_view what) {
      if (!(std::isfinite(value) && value > 0.0))
        errors.push_back(error(settings, fmt::format("the motor of {}: {} must be > 0, not {} "
                                                     "(the gains scale with its torque and "
                                                     "no-load speed)",
                                                     kJointNames[i], what, value)));
    };
    positive(m.gear_ratio, "the gear ratio");
    positive(m.gear_efficiency, "the gear efficiency");
    positive(m.torque_constant_N_m_per_A, "the torque constant");
    positive(m.back_emf_V_s_per_rad, "the back-EMF constant");
    positive(m.resistance_ohm, "the resistance");
    positive(m.supply_V, "the supply voltage");
    const JointControlSettings& s = settings.joints[i];
    if (s.rate_estimator == RateEstimator::filtered_difference && sample_s > 0.0 &&
        !(s.derivative_cutoff_Hz < 0.5 / sample_s))
      errors.push_back(error(
          settings, fmt::format("{}: cutoff_Hz = {} is not below the Nyquist "
                                "frequency {} Hz of T = {} s",
                                kJointNames[i], s.derivative_cutoff_Hz, 0.5 / sample_s, sample_s)));
  }
  if (!errors.empty()) return Result<ControllerSet>::failure(std::move(errors));
  auto joints =
      make_joints(settings, motors, sensors, sample_s, std::make_index_sequence<kJointCount>{});
  return Result<ControllerSet>::success(
      ControllerSet(std::move(settings), std::move(joints), sample_s));
}

void ControllerSet::step(ControllerState& state, const ControlInput& in, ControlOutput& out) const {
  std::size_t saturated = 0;
  PerControlTerm sums{};
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const auto j = static_cast<Eigen::Index>(i);
    const JointInput joint{in.reference_deg[j],
                           in.reference_velocity_deg_s[j],
                           in.reference_acceleration_deg_s2[j],
                           in.measured_deg[j],
                           in.nominal.inertia_kg_m2[j],
                           in.nominal.bias_N_m[j],
                           in.nominal.patient_N_m[j]};
    const JointOutput o = joints_[i].step(state.joints[i], joint);
    out.duty[j] = o.duty;
    out.error_deg[j] = o.error_deg;
    out.error_rate_deg_s[j] = o.error_rate_deg_s;
    out.velocity_deg_s[j] = o.velocity_deg_s;
    out.integral_duty[j] = state.joints[i].integral_duty;
    out.saturated[i] = o.saturated;
    saturated += o.saturated ? 1 : 0;
    const PerControlTerm terms = o.terms.by_term();
    for (std::size_t k = 0; k < kControlTermCount; ++k)
      sums[k] += std::abs(terms[k]);
  }
  out.saturated_count = saturated;
  out.abs_term_duty = sums;
}

}  // namespace dorsa::engine
