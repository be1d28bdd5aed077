#include "engine/force/return_to_neutral.hpp"

#include <algorithm>
#include <cmath>

namespace dorsa::engine {
namespace {

TrunkPosture scaled(const TrunkPosture& p, double lambda) {
  return {lambda * p.flexion_deg, lambda * p.side_flexion_deg, lambda * p.rotation_deg};
}

}  // namespace

void ReturnToNeutral::begin(const KinematicMap& map, const TrunkPosture& from_posture,
                            const JointVector& from_joints_deg, double duration_s) {
  map_ = &map;
  from_ = from_posture;
  residual_deg_ = from_joints_deg - map.joints_deg(from_posture);
  duration_s_ = duration_s > 0.0 ? duration_s : 1e-9;
}

void ReturnToNeutral::sample(double elapsed_s, JointVector& position_deg,
                             JointVector& velocity_deg_s, JointVector& acceleration_deg_s2) const {
  const double u = std::clamp(elapsed_s / duration_s_, 0.0, 1.0);
  const double s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
  const double ds = 30.0 * u * u * (1.0 - u) * (1.0 - u) / duration_s_;
  const double dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (duration_s_ * duration_s_);
  const double lambda = 1.0 - s;
  const double dlambda = -ds;
  const double ddlambda = -dds;
  // Central differences in λ, one-sided in range: λ ± h stays a posture between ψ₀ and neutral
  // or a little beyond (h·|ψ₀| ≤ 0.6° for the clinical maxima), where Q is smooth.
  constexpr double h = 0.01;
  const JointVector q = map_->joints_deg(scaled(from_, lambda));
  const JointVector q_plus = map_->joints_deg(scaled(from_, lambda + h));
  const JointVector q_minus = map_->joints_deg(scaled(from_, lambda - h));
  const JointVector dq = (q_plus - q_minus) / (2.0 * h);
  const JointVector ddq = (q_plus - 2.0 * q + q_minus) / (h * h);
  position_deg = q + lambda * residual_deg_;
  velocity_deg_s = (dq + residual_deg_) * dlambda;
  acceleration_deg_s2 = ddq * (dlambda * dlambda) + (dq + residual_deg_) * ddlambda;
}

double ReturnToNeutral::duration_for(const TrunkPosture& posture, double peak_speed_deg_s,
                                     double min_s) {
  const double distance_deg =
      std::max({std::abs(posture.flexion_deg), std::abs(posture.side_flexion_deg),
                std::abs(posture.rotation_deg)});
  const double d = peak_speed_deg_s > 0.0 ? 1.875 * distance_deg / peak_speed_deg_s : min_s;
  return std::max(d, min_s);
}

}  // namespace dorsa::engine
