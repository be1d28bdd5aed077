// Eq. 4, the mechanical impedance the reference follows when the patient pushes back:
//   M_m Δ'' + C_m Δ' + K_m Δ = f_ext,
// here per trunk axis (flexion, side flexion, rotation; diagonal M_m, C_m, K_m as the paper says
// they usually are), with Δ the posture the reference gives way by, in degrees, and f_ext the
// generalized force of the pads' excess on that axis, in N·m (force_yield.hpp). Without force
// Δ relaxes back to 0 along the same dynamics: the reference returns onto the plan without a jump.
#pragma once

#include <Eigen/Core>

namespace dorsa::engine {

/// Flexion, side flexion, rotation (TrunkAxis order).
using PostureVector = Eigen::Vector3d;

struct ImpedanceParameters {
  double inertia_N_m_s2_per_deg = 0.01;  ///< M_m (0: first order)
  double damping_N_m_s_per_deg = 0.2;    ///< C_m (> 0)
  double stiffness_N_m_per_deg = 0.1;    ///< K_m
};

struct ImpedanceState {
  PostureVector offset_deg = PostureVector::Zero();           ///< Δ
  PostureVector rate_deg_s = PostureVector::Zero();           ///< Δ'
  PostureVector acceleration_deg_s2 = PostureVector::Zero();  ///< Δ''
};

class ImpedanceYield {
 public:
  /// |Δ| is bounded by max_offset_deg per axis (a bound reached stops that axis: rate 0).
  ImpedanceYield(const ImpedanceParameters& parameters, double max_offset_deg);

  /// One period of eq. 4 under the generalized force f_ext (N·m per axis), by backward Euler:
  /// unconditionally stable for any M_m ≥ 0, C_m > 0, K_m ≥ 0 and period, so that a stiff
  /// choice cannot make the reference oscillate on its own. Returns true when a bound was hit.
  bool step(const PostureVector& force_N_m, double dt_s);

  /// Back to rest at Δ = 0 (after an abandon's return to neutral, or a restart).
  void reset() { state_ = ImpedanceState{}; }

  [[nodiscard]] const ImpedanceState& state() const { return state_; }
  [[nodiscard]] const ImpedanceParameters& parameters() const { return parameters_; }
  /// Δ and Δ' both below the given sizes on every axis.
  [[nodiscard]] bool at_rest(double offset_deg, double rate_deg_s) const;

 private:
  ImpedanceParameters parameters_;
  double max_offset_deg_;
  ImpedanceState state_;
};

}  // namespace dorsa::engine
