// Exponentially weighted (forgetting-factor) recursive least squares: the estimator that eq. 5
// stands for. Eq. 5 as printed integrates the per-instant solutions (ΓΓᵀ)⁻¹ f Γᵀ, but ΓΓᵀ of one
// sample has rank 1 and no inverse; what the weighting e^{−λ(t−τ)} means is the least-squares fit
// that minimises ∫ e^{−λ(t−τ)} (f − θᵀΓ)² dτ, solved recursively here, one sample a tick.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace dorsa::engine {

/// y ≈ θᵀφ with θ, φ ∈ ℝᴺ. Each update multiplies the weight of every earlier sample by
/// `forgetting_factor` (λ_tick = e^{−λT} for eq. 5's rate λ and tick T). Without excitation the
/// covariance grows by 1/λ_tick a tick (wind-up); it is bounded at the prior's trace, so that the
/// estimator is never less certain than before the first sample and a poorly excited direction
/// does not blow up the gain. No allocation: fixed-size Eigen.
template <int N>
class ForgettingLeastSquares {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;

  /// `prior_variance`: the variance of each parameter before any data (θ₀ = 0), in the
  /// parameters' units squared; its trace, N·prior_variance, bounds the covariance.
  ForgettingLeastSquares(double forgetting_factor, double prior_variance)
      : lambda_(forgetting_factor), prior_variance_(prior_variance) {
    reset();
  }

  void reset() {
    theta_.setZero();
    p_ = Matrix::Identity() * prior_variance_;
    weighted_squares_ = 0.0;
    weight_ = 0.0;
  }

  /// One sample. Returns the a-priori residual y − θᵀφ.
  double update(const Vector& phi, double y) {
    const double residual = y - theta_.dot(phi);
    const Vector p_phi = p_ * phi;
    const double denominator = lambda_ + phi.dot(p_phi);
    const Vector gain = p_phi / denominator;
    theta_ += gain * residual;
    p_ = (p_ - gain * p_phi.transpose()) / lambda_;
    p_ = 0.5 * (p_ + p_.transpose());  // rounding must not make it asymmetric
    const double bound = static_cast<double>(N) * prior_variance_;
    const double trace = p_.trace();
    if (trace > bound) p_ *= bound / trace;
    // The a-posteriori residual, weighted like the fit: the noise variance's estimate.
    const double after = y - theta_.dot(phi);
    weighted_squares_ = lambda_ * weighted_squares_ + after * after;
    weight_ = lambda_ * weight_ + 1.0;
    return residual;
  }

  [[nodiscard]] const Vector& parameters() const { return theta_; }
  [[nodiscard]] const Matrix& covariance() const { return p_; }
  /// The residual's variance over the fit's memory (0 before N samples).
  [[nodiscard]] double residual_variance() const {
    const double dof = weight_ - static_cast<double>(N);
    return dof > 0.0 ? weighted_squares_ / dof : 0.0;
  }
  /// Σ λ_tick^k: the number of samples the fit effectively remembers (→ 1/(1 − λ_tick)).
  [[nodiscard]] double effective_samples() const { return weight_; }
  /// Standard error of parameter i: √(P_ii σ²), the least-squares covariance scaled by the
  /// residual variance (P is (Σ λᵏ φφᵀ)⁻¹ once the data outweigh the prior).
  [[nodiscard]] double standard_error(int i) const {
    const double v = p_(i, i) * residual_variance();
    return v > 0.0 ? std::sqrt(v) : 0.0;
  }

 private:
  double lambda_;
  double prior_variance_;
  Vector theta_;
  Matrix p_;
  double weighted_squares_ = 0.0;
  double weight_ = 0.0;
};

}  // namespace dorsa::engine
