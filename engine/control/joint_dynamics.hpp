// One joint's nominal dynamics at one tick, in the controller's units (degrees), formed from the
// nominal model's terms (nominal_terms.hpp) and the joint's motor (dc_motor.hpp):
//   M_ii q̈ = τ_motor − bias_i + τ_r,i,  τ_motor = torque_per_duty·duty − back_emf_damping·ω,
// so q̈ = g_i·duty + f_i + p_i with (eq. 7, 11)
//   g_i = torque_per_duty / M_ii,  f_i = −(bias_i + back_emf_damping·ω) / M_ii,
//   p_i = τ_r,i / M_ii.
#pragma once

#include <numbers>

#include "engine/model/dc_motor.hpp"

namespace dorsa::engine {

inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;

struct JointDynamics {
  double gain_deg_s2 = 1.0;     ///< g_i: acceleration per unit duty at standstill
  double damping_per_s = 0.0;   ///< back-EMF damping / M_ii: f_i's slope in ω
  double drift_deg_s2 = 0.0;    ///< −bias_i / M_ii: f_i at standstill
  double patient_deg_s2 = 0.0;  ///< p_i = τ_r,i / M_ii; eq. 11's u_{i,f} = −p_i cancels it

  /// From SI terms: M_ii [kg·m²], bias_i and τ_r,i [N·m].
  static JointDynamics of(const DcMotor& motor, double inertia_kg_m2, double bias_N_m,
                          double patient_N_m) {
    return of(motor.torque_per_duty_N_m(), motor.back_emf_damping_N_m_s(), inertia_kg_m2, bias_N_m,
              patient_N_m);
  }
  /// The same from the motor's ∂τ/∂d and −∂τ/∂ω, computed once (the control tick's form).
  static JointDynamics of(double torque_per_duty_N_m, double back_emf_damping_N_m_s,
                          double inertia_kg_m2, double bias_N_m, double patient_N_m) {
    const double per_inertia = 1.0 / inertia_kg_m2;
    return {torque_per_duty_N_m * per_inertia * kDegPerRad, back_emf_damping_N_m_s * per_inertia,
            -bias_N_m * per_inertia * kDegPerRad, patient_N_m * per_inertia * kDegPerRad};
  }

  /// f_i at a joint speed [deg/s] (eq. 11: the known part of the drift).
  double f_deg_s2(double velocity_deg_s) const {
    return drift_deg_s2 - damping_per_s * velocity_deg_s;
  }

  /// q̈ for a duty cycle (not clamped here) at a joint speed.
  double acceleration_deg_s2(double duty, double velocity_deg_s) const {
    return gain_deg_s2 * duty + f_deg_s2(velocity_deg_s) + patient_deg_s2;
  }
};

}  // namespace dorsa::engine
