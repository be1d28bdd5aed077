#include "engine/loop/simulation.hpp"

#include <cmath>
#include <utility>

#include <fmt/format.h>

#include "engine/control/controller_settings.hpp"
#include "engine/loop/control_period.hpp"
#include "engine/safety/safety_settings.hpp"

namespace dorsa::engine {
namespace {

template <class T, class U>
Result<T> fail_with(Result<U>& failed) {
  return Result<T>::failure(std::move(failed.diagnostics));
}

}  // namespace

ControllerSet::Sensors sensor_channels(const SensorSettings& s) {
  ControllerSet::Sensors out{};
  const DigitalLowPass digital(s.digital_cutoff_Hz, s.sample_period_s);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    SensorChannel& c = out[j];
    c.analog_cutoff_Hz = s.analog_cutoff_Hz;
    c.digital_filter = true;
    c.digital_b = digital.b;
    c.digital_a = digital.a;
    c.step_deg = s.joint_step_deg(j);
    c.noise_rms_deg = s.pot_noise_lsb * c.step_deg;
  }
  return out;
}

JointVector alternating_offsets(double error_deg) {
  JointVector out;
  for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(kJointCount); ++j)
    out[j] = (j % 2 == 0 ? 1.0 : -1.0) * error_deg;
  return out;
}

Simulation::Simulation(Plan plan, SimulationSpec spec, const SupervisedMachine& machine,
                       ReferenceTrajectory references, std::unique_ptr<SimulatedOrthosis> plant,
                       ControllerSet controllers, SafetySettings safety, const KinematicMap& map,
                       ForceSettings force)
    : plan_(std::move(plan)),
      spec_(std::move(spec)),
      machine_(machine),
      references_(std::move(references)),
      plant_(std::move(plant)),
      controllers_(std::move(controllers)),
      safety_(safety),
      map_(&map),
      force_(force) {}

Result<std::unique_ptr<Simulation>> Simulation::prepare(const Plan& plan, const KinematicMap& map,
                                                        const SimulationSpec& spec) {
  using Out = Result<std::unique_ptr<Simulation>>;
  Result<ReferenceTrajectory> references = ReferenceTrajectory::build(plan, map);
  if (!references.ok()) return fail_with<std::unique_ptr<Simulation>>(references);
  Result<std::unique_ptr<SimulatedOrthosis>> plant =
      make_simulated_orthosis(spec.models_dir, spec.body, spec.plant);
  if (!plant.ok()) return fail_with<std::unique_ptr<Simulation>>(plant);
  Result<ControllerSettings> settings = load_controller(spec.models_dir, spec.controller);
  if (!settings.ok()) return fail_with<std::unique_ptr<Simulation>>(settings);
  // The controllers know the motors as catalogued (models/motors.toml), not the plant's
  // perturbed ones: robustness to that difference is the point (paper §2.3).
  Result<ControllerSet> controllers =
      ControllerSet::create(std::move(*settings.value), (*plant.value)->motors(), spec.period_s,
                            sensor_channels((*plant.value)->sensor_settings()));
  if (!controllers.ok()) return fail_with<std::unique_ptr<Simulation>>(controllers);
  if (Diagnostics d = check_control_period(**plant.value, *controllers.value); has_errors(d))
    return Out::failure(std::move(d));
  Result<SafetySettings> safety =
      spec.safety ? Result<SafetySettings>::success(*spec.safety)
                  : load_safety_settings(spec.models_dir / std::string(kSafetySettingsFile));
  if (!safety.ok()) return fail_with<std::unique_ptr<Simulation>>(safety);
  Result<ForceSettings> force =
      spec.force ? Result<ForceSettings>::success(*spec.force)
                 : load_force_settings(spec.models_dir / std::string(kForceSettingsFile));
  if (!force.ok()) return fail_with<std::unique_ptr<Simulation>>(force);
  if (!(std::isfinite(spec.initial_error_deg) && spec.initial_error_deg >= 0.0 &&
        spec.initial_error_deg < safety.value->max_tracking_error_deg)) {
    Diagnostic d;
    d.path = "--initial-error";
    d.message = fmt::format(
        "an initial error of {} deg must be at least 0 and below the supervisor's "
        "max_tracking_error_deg = {} deg (models/{}): a start further away is a stop by design",
        spec.initial_error_deg, safety.value->max_tracking_error_deg, kSafetySettingsFile);
    return Out::failure({std::move(d)});
  }
  // The supervisor knows the motors as catalogued: the fastest each can turn its joint.
  JointVector no_load_deg_s;
  for (std::size_t j = 0; j < kJointCount; ++j)
    no_load_deg_s[static_cast<Eigen::Index>(j)] =
        (*plant.value)->motors()[j].no_load_speed_rad_s() * 180.0 / 3.14159265358979323846;
  return Out::success(std::unique_ptr<Simulation>(new Simulation(
      plan, spec, supervised_machine(map, no_load_deg_s), std::move(*references.value),
      std::move(*plant.value), std::move(*controllers.value), *safety.value, map, *force.value)));
}

LoopResult Simulation::run(TelemetrySink& sink, OperatorCommands& commands,
                           const LoopSettings& settings) {
  if (spec_.initial_error_deg > 0.0 && !displaced_) {
    plant_->displace_joints(alternating_offsets(spec_.initial_error_deg));
    displaced_ = true;
  }
  SafetySupervisor supervisor(safety_, machine_);
  const LoopParts parts{plan_,        references_, *plant_, plant_.get(), plant_->nominal_model(),
                        controllers_, supervisor,  sink,    commands,     map_,
                        &force_};
  // An initial error is there to start the controllers off their reference (bounded below the
  // tracking rule, so safe without a ramp): a start ramp would take it away.
  LoopSettings run = settings;
  if (spec_.initial_error_deg > 0.0) run.start_ramp = false;
  return run_therapy(parts, run);
}

}  // namespace dorsa::engine
