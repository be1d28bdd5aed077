#include "engine/force/impedance_yield.hpp"

#include <algorithm>
#include <cmath>

namespace dorsa::engine {

ImpedanceYield::ImpedanceYield(const ImpedanceParameters& parameters, double max_offset_deg)
    : parameters_(parameters), max_offset_deg_(max_offset_deg) {}

bool ImpedanceYield::step(const PostureVector& force_N_m, double dt_s) {
  const double M = parameters_.inertia_N_m_s2_per_deg;
  const double C = parameters_.damping_N_m_s_per_deg;
  const double K = parameters_.stiffness_N_m_per_deg;
  bool bounded = false;
  for (Eigen::Index a = 0; a < 3; ++a) {
    // Eq. 4 backward Euler: x₁ = x₀ + T v₁, M (v₁ − v₀)/T + C v₁ + K x₁ = f
    //   ⇒ v₁ = (M v₀ / T + f − K x₀) / (M / T + C + K T).
    const double x0 = state_.offset_deg[a];
    const double v0 = state_.rate_deg_s[a];
    double v1 = (M * v0 / dt_s + force_N_m[a] - K * x0) / (M / dt_s + C + K * dt_s);
    double x1 = x0 + dt_s * v1;
    if (std::abs(x1) > max_offset_deg_) {
      x1 = std::clamp(x1, -max_offset_deg_, max_offset_deg_);
      v1 = (x1 - x0) / dt_s;
      bounded = true;
    }
    state_.acceleration_deg_s2[a] = (v1 - v0) / dt_s;
    state_.rate_deg_s[a] = v1;
    state_.offset_deg[a] = x1;
  }
  return bounded;
}

bool ImpedanceYield::at_rest(double offset_deg, double rate_deg_s) const {
  return state_.offset_deg.cwiseAbs().maxCoeff() < offset_deg &&
         state_.rate_deg_s.cwiseAbs().maxCoeff() < rate_deg_s;
}

}  // namespace dorsa::engine
