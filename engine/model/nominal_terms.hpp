// The nominal model's terms that eq. 11 uses, for all joints at one instant.
#pragma once

#include "dsl/plan/joints.hpp"
#include "dsl/plan/pads.hpp"

namespace dorsa::engine {

/// Joint-space terms of the nominal orthosis model (SI units: kg·m², N·m), from which a joint's
/// controller forms f_i, g_i and u_{i,f} of eq. 11 with its motor (dc_motor.hpp):
///   g_i = torque_per_duty / M_ii,  f_i = −(bias_i + back-EMF damping·ω_i) / M_ii,
///   u_{i,f} = −patient_i / M_ii (cancels the measured patient force).
struct NominalTerms {
  JointVector inertia_kg_m2 = JointVector::Ones();  ///< M_ii incl. reflected rotor inertia
  JointVector bias_N_m =
      JointVector::Zero();  ///< gravity + Coriolis + passive (qfrc_bias − qfrc_passive)
  JointVector patient_N_m =
      JointVector::Zero();  ///< τ_r = Jᵀ f_ext from the measured pad forces (eq. 1)
  /// ∂τ_r/∂F_pad: column p is the joint torque per newton of pad p's reading (m), so that
  /// patient_N_m = pad_torque_arm_m · F. The force yield projects a pad's excess alone through
  /// it (engine/force).
  Eigen::Matrix<double, kJointCount, kPadCount> pad_torque_arm_m =
      Eigen::Matrix<double, kJointCount, kPadCount>::Zero();
  /// The same per newton of a three-axis cell's shear channels, along the cell's x and y axes
  /// (the skin's tangents under the pad as the orthosis knows them): what τ_r misses where the
  /// cells read the normal only. Not in patient_N_m (eq. 11's u_f stays on the normal:
  /// docs/force.md); patient_with_shear_N_m adds them.
  Eigen::Matrix<double, kJointCount, kPadCount> pad_shear_x_arm_m =
      Eigen::Matrix<double, kJointCount, kPadCount>::Zero();
  Eigen::Matrix<double, kJointCount, kPadCount> pad_shear_y_arm_m =
      Eigen::Matrix<double, kJointCount, kPadCount>::Zero();
};

/// τ_r = Σ_p J_pᵀ(−f_p) of the full tared reading of three-axis cells, normal and both shear
/// channels (eq. 1): what the patient puts on each joint, for eq. 5's identification.
[[nodiscard]] inline JointVector patient_with_shear_N_m(const NominalTerms& terms,
                                                        const PadForces& shear_x_N,
                                                        const PadForces& shear_y_N) {
  JointVector tau = terms.patient_N_m;
  for (std::size_t p = 0; p < kPadCount; ++p) {
    const auto c = static_cast<Eigen::Index>(p);
    tau += terms.pad_shear_x_arm_m.col(c) * shear_x_N[p] +
           terms.pad_shear_y_arm_m.col(c) * shear_y_N[p];
  }
  return tau;
}

}  // namespace dorsa::engine
