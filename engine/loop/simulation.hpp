// A therapy on the simulated orthosis, put together from the models folder: the plant and its
// body, the references through the pad-keeping map, the controllers and the supervisor. What
// `dorsa run --sim`, `dorsa demo`, the closed-loop tests and the benchmarks share.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "dsl/plan/diagnostic.hpp"
#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/plan.hpp"
#include "engine/control/controller_set.hpp"
#include "engine/loop/therapy_loop.hpp"
#include "engine/plant/simulated_orthosis.hpp"
#include "engine/safety/safety_supervisor.hpp"
#include "engine/trajectory/reference_trajectory.hpp"

namespace dorsa::engine {

struct SimulationSpec {
  std::filesystem::path models_dir;
  std::string body = "medium";  ///< a profile of models/patients/ (dummy or volunteer)
  std::string controller{kDefaultController};
  PlantOptions plant;      ///< seed, perturbation, noise, guarding
  double period_s = 0.01;  ///< T of the controllers and the loop
};

class Simulation {
 public:
  /// Loads everything the spec names; builds the references of `plan` through `map` (which the
  /// plan was checked against). Every error of every file is a diagnostic.
  [[nodiscard]] static Result<std::unique_ptr<Simulation>> prepare(const Plan& plan,
                                                                   const KinematicMap& map,
                                                                   const SimulationSpec& spec);

  /// Runs the therapy once, from rest to rest, at the spec's period (settings.period_s is
  /// ignored: the controllers were made for that T).
  LoopResult run(TelemetrySink& sink, OperatorCommands& commands, LoopSettings settings);

  [[nodiscard]] const Plan& plan() const { return plan_; }
  [[nodiscard]] const ReferenceTrajectory& references() const { return references_; }
  [[nodiscard]] const ControllerSet& controllers() const { return controllers_; }
  [[nodiscard]] SimulatedOrthosis& plant() { return *plant_; }
  [[nodiscard]] const SafetySettings& safety() const { return safety_; }
  [[nodiscard]] const SimulationSpec& spec() const { return spec_; }
  [[nodiscard]] const JointLimits& joint_limits() const { return machine_.range; }
  [[nodiscard]] const SupervisedMachine& machine() const { return machine_; }

 private:
  Simulation(Plan plan, SimulationSpec spec, const SupervisedMachine& machine,
             ReferenceTrajectory references, std::unique_ptr<SimulatedOrthosis> plant,
             ControllerSet controllers, SafetySettings safety);

  Plan plan_;
  SimulationSpec spec_;
  SupervisedMachine machine_;
  ReferenceTrajectory references_;
  std::unique_ptr<SimulatedOrthosis> plant_;
  ControllerSet controllers_;
  SafetySettings safety_;
};

}  // namespace dorsa::engine
