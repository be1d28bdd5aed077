// A therapy on the simulated orthosis, put together from the models folder: the plant and its
// body, the references through the pad-keeping map, the controllers and the supervisor. What
// `dorsa run --sim`, `dorsa demo`, the closed-loop tests and the benchmarks share.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "dsl/plan/control_period.hpp"
#include "dsl/plan/diagnostic.hpp"
#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/plan.hpp"
#include "engine/control/controller_set.hpp"
#include "engine/force/force_settings.hpp"
#include "engine/loop/therapy_loop.hpp"
#include "engine/plant/simulated_orthosis.hpp"
#include "engine/safety/safety_supervisor.hpp"
#include "engine/trajectory/reference_trajectory.hpp"

namespace dorsa::engine {

struct SimulationSpec {
  std::filesystem::path models_dir;
  std::string body = "medium";  ///< a body of models/bodies/ (foam dummy or volunteer)
  std::string controller{kDefaultController};
  PlantOptions plant;                  ///< seed, perturbation, noise, guarding
  double period_s = kControlPeriod_s;  ///< T: the controllers are made for it, the loop ticks at it
  /// Every joint starts this far from its reference, signs alternating in kJointNames order
  /// (theta11 +, theta12 −, …): the sliding mode's convergence, which a start on the reference
  /// never exercises. Must stay below the supervisor's max_tracking_error_deg.
  double initial_error_deg = 0.0;
  /// The supervisor's thresholds for an engineer's study; none: models/safety.toml, as a therapy.
  std::optional<SafetySettings> safety;
  /// The force part's parameters for an engineer's study; none: models/force.toml.
  std::optional<ForceSettings> force;
};

/// The offsets of SimulationSpec::initial_error_deg: +e, −e, +e, … in kJointNames order.
[[nodiscard]] JointVector alternating_offsets(double error_deg);

/// The measurement chain as the controllers' estimators see it, joint by joint: the catalogued
/// filters, and the ADC's step and noise scaled by each potentiometer's gear (docs/plant.md,
/// "Sensors").
[[nodiscard]] ControllerSet::Sensors sensor_channels(const SensorSettings& settings);

class Simulation {
 public:
  /// Loads everything the spec names; builds the references of `plan` through `map` (which the
  /// plan was checked against, and which must outlive the simulation: the force yield and the
  /// return to neutral evaluate it). Every error of every file is a diagnostic.
  [[nodiscard]] static Result<std::unique_ptr<Simulation>> prepare(const Plan& plan,
                                                                   const KinematicMap& map,
                                                                   const SimulationSpec& spec);

  /// Runs the therapy once, from rest to rest, at the spec's period.
  LoopResult run(TelemetrySink& sink, OperatorCommands& commands, const LoopSettings& settings);

  [[nodiscard]] const Plan& plan() const { return plan_; }
  [[nodiscard]] const ReferenceTrajectory& references() const { return references_; }
  [[nodiscard]] const ControllerSet& controllers() const { return controllers_; }
  [[nodiscard]] SimulatedOrthosis& plant() { return *plant_; }
  [[nodiscard]] const SimulatedOrthosis& plant() const { return *plant_; }
  [[nodiscard]] const SafetySettings& safety() const { return safety_; }
  [[nodiscard]] const ForceSettings& force() const { return force_; }
  [[nodiscard]] const SimulationSpec& spec() const { return spec_; }
  [[nodiscard]] const JointLimits& joint_limits() const { return machine_.range; }
  [[nodiscard]] const SupervisedMachine& machine() const { return machine_; }

 private:
  Simulation(Plan plan, SimulationSpec spec, const SupervisedMachine& machine,
             ReferenceTrajectory references, std::unique_ptr<SimulatedOrthosis> plant,
             ControllerSet controllers, SafetySettings safety, const KinematicMap& map,
             ForceSettings force);

  Plan plan_;
  SimulationSpec spec_;
  SupervisedMachine machine_;
  ReferenceTrajectory references_;
  std::unique_ptr<SimulatedOrthosis> plant_;
  ControllerSet controllers_;
  SafetySettings safety_;
  const KinematicMap* map_;
  ForceSettings force_;
  bool displaced_ = false;  ///< the initial error is applied once, at the first run
};

}  // namespace dorsa::engine
