// The first-order arm rows of models/kinematic-map.toml, fitted to the pad-keeping inverse
// kinematics: the linearization of Q at neutral, and the mechanical range every arm joint needs
// over the clinical posture box. engine/tools/fit_arm_rows prints them in the file's format.
#pragma once

#include <string>

#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/posture.hpp"
#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"

namespace dorsa::engine {

struct ArmRowFit {
  /// ∂Q/∂posture at neutral by central differences (arm rows; the column rows as in the file).
  KinematicCoefficients deg_per_deg = KinematicCoefficients::Zero();
  /// Each joint's extremes over a grid of the posture box, exact Q.
  JointLimits ik_range{};
  /// The same for the first-order rows at the box's corners (what the trajectory loader checks).
  JointLimits linear_range{};
  /// Both ranges with `margin_deg` on each side, rounded outwards to 5 degrees.
  JointLimits suggested_limits{};
  double max_pad_error_m = 0.0;
  bool all_converged = true;
  int postures = 0;
};

/// step_deg: central-difference half-step; the grid takes every 5° of flexion, 5° of side
/// flexion and 4.5° of rotation in `box`, corners included.
[[nodiscard]] ArmRowFit fit_arm_rows(const PadConsistentKinematicMap& map,
                                     const PostureMaxima& box = kClinicalMaxima,
                                     double margin_deg = 10.0, double step_deg = 0.5);

/// The arm joints' [[joint]] tables in the format of models/kinematic-map.toml.
[[nodiscard]] std::string format_arm_rows(const ArmRowFit& fit);

}  // namespace dorsa::engine
