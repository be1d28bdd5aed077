// On-line identification of the patient's trunk impedance per axis (eq. 5 fitting eq. 4's
// M_m, C_m, K_m, diagonal as §2.2 says they usually are): what the pads push against is
// f_ext = K_st(φ_s − φ) of §2.2 plus the trunk's damping and inertia.
//
//   auto estimator = TrunkImpedanceEstimator::make(map, settings, T);
//   every tick: estimator.update({angle_deg, tau_r_N_m, valid});   // no allocation
//   estimator.axes()[a].stiffness_N_m_per_deg                        // NaN until excited
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string_view>

#include "dsl/plan/diagnostic.hpp"
#include "dsl/plan/joints.hpp"
#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/posture.hpp"
#include "engine/identification/forgetting_least_squares.hpp"
#include "engine/identification/identification_settings.hpp"
#include "engine/identification/state_variable_filter.hpp"
#include "engine/trajectory/posture_jacobian.hpp"

namespace dorsa::engine {

/// What a tick gives the estimator: the measured joints and τ_r = Jᵀ f_ext of the nominal model
/// (NominalTerms::patient_N_m, from the tared pad forces), the torque the patient puts on each
/// joint. `valid` is false when τ_r was not formed this tick (drive cut, before the attach).
struct IdentificationSample {
  const JointVector& angle_deg;
  const JointVector& patient_N_m;
  bool valid = true;
};

/// The state of one axis's figure, recorded as a code (the `ident_state_*` columns).
enum class AxisIdentification : std::uint8_t {
  not_excited = 0,  ///< the axis has not yet moved min_excursion_deg: no figure
  identified = 1,   ///< excited: the stiffness is the fit's
  /// Excited, but the pads' sensors show less resistance over the excursion than
  /// min_resistance_N_m (or a negative one): what they cannot see (shear on normal-only cells)
  /// is not the trunk's stiffness.
  not_observed = 2,
};

struct AxisImpedance {
  AxisIdentification state = AxisIdentification::not_excited;
  double posture_deg = 0.0;  ///< ψ measured from the column's joints
  double min_deg = std::numeric_limits<double>::infinity();  ///< ψ's range so far
  double max_deg = -std::numeric_limits<double>::infinity();
  double stiffness_N_m_per_deg = std::numeric_limits<double>::quiet_NaN();
  double stiffness_se_N_m_per_deg = std::numeric_limits<double>::quiet_NaN();
  /// Damping and inertia where the data determine them (|value| > 3 standard errors), else NaN.
  double damping_N_m_s_per_deg = std::numeric_limits<double>::quiet_NaN();
  double inertia_N_m_s2_per_deg = std::numeric_limits<double>::quiet_NaN();
  double identified_at_s = -1.0;  ///< when the axis became excited (−1: not yet)
  /// The fit's stiffness whatever the state (NaN before excitation): for the record's reason.
  double fitted_N_m_per_deg = std::numeric_limits<double>::quiet_NaN();
  [[nodiscard]] double excursion_deg() const { return max_deg > min_deg ? max_deg - min_deg : 0.0; }
};

using TrunkImpedance = std::array<AxisImpedance, kTrunkAxisCount>;  ///< kTrunkAxes order

class TrunkImpedanceEstimator {
 public:
  /// The map must be the one the references follow. Its column rows (alpha1..alpha5) must be
  /// affine in the posture (both maps of the project take them from models/kinematic-map.toml):
  /// the measured posture is their least-squares inverse. Else an error.
  static Result<TrunkImpedanceEstimator> make(const KinematicMap& map,
                                              const IdentificationSettings& settings,
                                              double step_s);

  /// One tick. Allocates nothing; re-evaluates ∂Θ/∂ψ (six map evaluations) only when the
  /// posture has moved kJacobianRefresh_deg since the last time.
  void update(const IdentificationSample& sample);

  [[nodiscard]] const TrunkImpedance& axes() const { return axes_; }
  /// The axes that became identified in the last update (for an event), kTrunkAxes order.
  [[nodiscard]] const std::array<bool, kTrunkAxisCount>& newly_identified() const {
    return newly_identified_;
  }
  [[nodiscard]] TrunkPosture posture() const;
  [[nodiscard]] const IdentificationSettings& settings() const { return settings_; }
  [[nodiscard]] double time_s() const { return t_s_; }

  /// ∂Θ/∂ψ is re-evaluated when the posture has moved this far (the pad-keeping map's Jacobian
  /// changes by well under 1 % a degree).
  static constexpr double kJacobianRefresh_deg = 1.0;

 private:
  using Fit = ForgettingLeastSquares<4>;  // [K, C, M, offset] of eq. 4 per axis
  TrunkImpedanceEstimator(const KinematicMap& map, const IdentificationSettings& settings,
                          double step_s, const Eigen::Matrix<double, 3, 5>& column_inverse);

  const KinematicMap* map_;
  IdentificationSettings settings_;
  double step_s_;
  Eigen::Matrix<double, 3, 5> column_inverse_;  ///< ψ = C⁺ (Θ_column − Θ_column(neutral))
  Eigen::Matrix<double, 5, 1> column_neutral_deg_;
  PostureJacobian jacobian_ = PostureJacobian::Zero();
  Eigen::Vector3d jacobian_at_deg_ = Eigen::Vector3d::Zero();
  bool have_jacobian_ = false;
  bool started_ = false;
  double t_s_ = 0.0;
  std::array<StateVariableFilter, kTrunkAxisCount> posture_filter_;
  std::array<StateVariableFilter, kTrunkAxisCount> force_filter_;
  std::array<Fit, kTrunkAxisCount> fit_;
  TrunkImpedance axes_{};
  std::array<bool, kTrunkAxisCount> newly_identified_{};
};

}  // namespace dorsa::engine
