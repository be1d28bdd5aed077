#include "engine/identification/trunk_impedance_estimator.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Dense>

namespace dorsa::engine {
namespace {

constexpr std::size_t kFirstColumnJoint = kJointCount - 5;  // alpha1..alpha5 end kJointNames
/// Critically damped: no overshoot of the filtered posture on a sigmoid.
constexpr double kFilterDamping = 1.0;

Eigen::Matrix<double, 5, 1> column_of(const JointVector& q) {
  return q.segment<5>(kFirstColumnJoint);
}

}  // namespace

Result<TrunkImpedanceEstimator> TrunkImpedanceEstimator::make(
    const KinematicMap& map, const IdentificationSettings& settings, double step_s) {
  const auto column_rows = [&](const TrunkPosture& at) -> Eigen::Matrix<double, 5, 3> {
    return posture_jacobian(map, at).bottomRows<5>();
  };
  const Eigen::Matrix<double, 5, 3> c = column_rows(kNeutral);
  // The inverse holds only if the column rows are the same everywhere: check at a far corner.
  const Eigen::Matrix<double, 5, 3> far = column_rows(TrunkPosture{40.0, 15.0, 15.0});
  if ((far - c).cwiseAbs().maxCoeff() > 1e-3)
    return Result<TrunkImpedanceEstimator>::failure(
        {Diagnostic{Severity::error,
                    {},
                    0,
                    0,
                    1,
                    "the kinematic map's column rows are not affine in the posture: the measured "
                    "posture cannot be read off the column",
                    {}}});
  const Eigen::Matrix3d normal = c.transpose() * c;
  if (std::abs(normal.determinant()) < 1e-9)
    return Result<TrunkImpedanceEstimator>::failure({Diagnostic{
        Severity::error,
        {},
        0,
        0,
        1,
        "the kinematic map's column does not move on every trunk axis: no posture to identify",
        {}}});
  return Result<TrunkImpedanceEstimator>::success(
      TrunkImpedanceEstimator(map, settings, step_s, normal.inverse() * c.transpose()));
}

TrunkImpedanceEstimator::TrunkImpedanceEstimator(const KinematicMap& map,
                                                 const IdentificationSettings& settings,
                                                 double step_s,
                                                 const Eigen::Matrix<double, 3, 5>& column_inverse)
    : map_(&map),
      settings_(settings),
      step_s_(step_s),
      column_inverse_(column_inverse),
      column_neutral_deg_(column_of(map.joints_deg(kNeutral))),
      posture_filter_{{{1.0, 1.0, step_s}, {1.0, 1.0, step_s}, {1.0, 1.0, step_s}}},
      force_filter_{{{1.0, 1.0, step_s}, {1.0, 1.0, step_s}, {1.0, 1.0, step_s}}},
      fit_{{{1.0, 1.0}, {1.0, 1.0}, {1.0, 1.0}}} {
  const double omega = 2.0 * std::numbers::pi * settings.filter_cutoff_Hz;
  // Eq. 5's weight e^{−λ(t−τ)}, sampled at the tick.
  const double per_tick = std::exp(-settings.forgetting_rate_per_s * step_s);
  const double prior = settings.prior_sigma * settings.prior_sigma;
  for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
    posture_filter_[a] = StateVariableFilter(omega, kFilterDamping, step_s);
    force_filter_[a] = StateVariableFilter(omega, kFilterDamping, step_s);
    fit_[a] = Fit(per_tick, prior);
  }
}

TrunkPosture TrunkImpedanceEstimator::posture() const {
  return TrunkPosture{axes_[0].posture_deg, axes_[1].posture_deg, axes_[2].posture_deg};
}

void TrunkImpedanceEstimator::update(const IdentificationSample& sample) {
  newly_identified_ = {};
  const Eigen::Vector3d psi = column_inverse_ * (column_of(sample.angle_deg) - column_neutral_deg_);
  for (std::size_t a = 0; a < kTrunkAxisCount; ++a)
    axes_[a].posture_deg = psi[static_cast<Eigen::Index>(a)];
  if (!sample.valid) return;  // τ_r of another tick: nothing to fit, and the filters hold

  if (!have_jacobian_ || (psi - jacobian_at_deg_).cwiseAbs().maxCoeff() >= kJacobianRefresh_deg) {
    jacobian_ = posture_jacobian(*map_, posture());
    jacobian_at_deg_ = psi;
    have_jacobian_ = true;
  }
  // The moment the patient puts on each trunk axis, by virtual work; the trunk's resistance of
  // eq. 4 is its opposite: M ψ'' + C ψ' + K ψ + offset = −(∂Θ/∂ψ)ᵀ τ_r.
  const Eigen::Vector3d resistance_N_m = -axis_torques_N_m(jacobian_, sample.patient_N_m);

  for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
    const auto i = static_cast<Eigen::Index>(a);
    StateVariableFilter& x = posture_filter_[a];
    StateVariableFilter& f = force_filter_[a];
    if (!started_) x.reset(psi[i]), f.reset(resistance_N_m[i]);
    x.update(psi[i]);
    f.update(resistance_N_m[i]);
    // Both sides through the same filter F(s): F·f = K F·ψ + C (F·ψ)' + M (F·ψ)'' + offset.
    fit_[a].update(Fit::Vector(x.value(), x.rate(), x.acceleration(), 1.0), f.value());

    AxisImpedance& axis = axes_[a];
    axis.min_deg = std::min(axis.min_deg, x.value());
    axis.max_deg = std::max(axis.max_deg, x.value());
    const bool was_reported = axis.state == AxisIdentification::identified;
    if (axis.excursion_deg() >= settings_.min_excursion_deg) {
      if (axis.identified_at_s < 0.0) axis.identified_at_s = t_s_;
      const Fit& fit = fit_[a];
      const double k = fit.parameters()[0];
      axis.fitted_N_m_per_deg = k;
      const bool observed = k * axis.excursion_deg() >= settings_.min_resistance_N_m;
      axis.state = observed ? AxisIdentification::identified : AxisIdentification::not_observed;
      const double nan = std::numeric_limits<double>::quiet_NaN();
      const auto determined = [&](int i) {
        const double value = fit.parameters()[i];
        return observed && std::abs(value) > 3.0 * fit.standard_error(i) ? value : nan;
      };
      axis.stiffness_N_m_per_deg = observed ? k : nan;
      axis.stiffness_se_N_m_per_deg = observed ? fit.standard_error(0) : nan;
      axis.damping_N_m_s_per_deg = determined(1);
      axis.inertia_N_m_s2_per_deg = determined(2);
    }
    newly_identified_[a] = !was_reported && axis.state == AxisIdentification::identified;
  }
  started_ = true;
  t_s_ += step_s_;
}

}  // namespace dorsa::engine
