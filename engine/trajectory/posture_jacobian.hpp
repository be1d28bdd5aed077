// ∂Θ/∂ψ: how the 23 joint angles move per degree of each trunk axis at a posture, the Jacobian
// of a kinematic map. The force part needs it both ways: to turn a posture offset into joint
// offsets (the eq. 4 yield) and, transposed, to project the joint torques τ_r = Jᵀ f_ext onto
// the trunk axes by virtual work (the eq. 5 identification of K_st per axis).
#pragma once

#include <Eigen/Core>

#include "dsl/plan/joints.hpp"
#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/posture.hpp"

namespace dorsa::engine {

/// Columns in kTrunkAxes order (flexion, side flexion, rotation); rows in kJointNames order;
/// degrees of joint per degree of posture.
using PostureJacobian = Eigen::Matrix<double, kJointCount, kTrunkAxisCount>;

/// Central differences of `map` at `posture`, ±step_deg on each axis (six evaluations of the map;
/// exact for an affine map whatever the step). The pad-keeping map is smooth but has no analytic
/// derivative, so differences are the one way that works for every KinematicMap; 0.5° keeps the
/// truncation error (∝ step²) far under the map's own solver tolerance.
[[nodiscard]] PostureJacobian posture_jacobian(const KinematicMap& map, const TrunkPosture& posture,
                                               double step_deg = 0.5);

/// The moment about each trunk axis of the joint torques τ, by virtual work: Qψ = (∂Θ/∂ψ)ᵀ τ.
/// The Jacobian is dimensionless (deg/deg is rad/rad), so Qψ is in N·m when τ is.
[[nodiscard]] inline Eigen::Vector3d axis_torques_N_m(const PostureJacobian& jacobian,
                                                      const JointVector& joint_torque_N_m) {
  return jacobian.transpose() * joint_torque_N_m;
}

}  // namespace dorsa::engine
