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
  /// patient_N_m = pad_torque_arm_m · F. Zero for a pad that read 0 N (its Jacobian is not
  /// evaluated). The force yield projects a pad's excess alone through it (engine/force).
  Eigen::Matrix<double, kJointCount, kPadCount> pad_torque_arm_m =
      Eigen::Matrix<double, kJointCount, kPadCount>::Zero();
};

}  // namespace dorsa::engine
