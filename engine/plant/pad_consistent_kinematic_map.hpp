// The kinematic map that keeps every pad on its body point along the whole path: the column from
// the linear map's biomechanical shares (models/kinematic-map.toml), the design body's trunk bent
// by the same shares at the same levels, and each arm's three joints the inverse kinematics that
// puts its pad where that trunk's body point is. With it, references never make the 23 motors
// fight each other through the pads (docs/kinematics.md, "The arms: keeping each pad on the body").
#pragma once

#include <array>
#include <filesystem>
#include <memory>

#include "dsl/plan/diagnostic.hpp"
#include "dsl/plan/joints.hpp"
#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/posture.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"

namespace dorsa::engine {

/// One solution of the arms' inverse kinematics.
struct PadKinematicsSolution {
  JointVector joints_deg = JointVector::Zero();
  double max_pad_error_m = 0.0;  ///< the largest pad-to-body-point distance left
  int iterations = 0;            ///< Newton iterations, summed over continuation steps
  bool converged = false;
};

/// Q(posture), evaluated exactly at every call (about 20 µs, bench/plant): a function of the
/// posture alone — every solve starts from the same deterministic guess, the linear map's
/// first-order arm rows, so the same posture gives the same 23 angles whatever was asked before.
/// Thread-safe (the solver's scratch is locked).
class PadConsistentKinematicMap final : public KinematicMap {
 public:
  /// models_dir/kinematic-map.toml (column rows, limits, first-order arm rows) and
  /// models_dir/plant.xml (the orthosis and the design body the pads are strapped to).
  [[nodiscard]] static Result<PadConsistentKinematicMap> load(
      const std::filesystem::path& models_dir);

  PadConsistentKinematicMap(PadConsistentKinematicMap&&) noexcept;
  PadConsistentKinematicMap& operator=(PadConsistentKinematicMap&&) noexcept;
  ~PadConsistentKinematicMap() override;

  /// The solution's joints; a posture whose arms cannot reach (far outside the clinical box)
  /// gives the closest the damped solver gets (see solve()).
  [[nodiscard]] JointVector joints_deg(const TrunkPosture& posture) const override;
  [[nodiscard]] const JointLimits& limits() const override { return linear_.limits(); }
  [[nodiscard]] bool affine() const override { return false; }

  [[nodiscard]] PadKinematicsSolution solve(const TrunkPosture& posture) const;

  /// The design body's trunk hinges (kTrunkHingeNames order, degrees) at a posture: the column's
  /// sagittal and frontal angles at each level, the whole rotation at the thoracic level.
  [[nodiscard]] std::array<double, 6> trunk_hinges_deg(const TrunkPosture& posture) const;

  [[nodiscard]] const LinearKinematicMap& linear() const { return linear_; }

 private:
  struct Solver;
  PadConsistentKinematicMap(LinearKinematicMap linear, std::unique_ptr<Solver> solver);

  LinearKinematicMap linear_;
  std::unique_ptr<Solver> solver_;
};

}  // namespace dorsa::engine
