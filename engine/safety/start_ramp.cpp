#include "engine/safety/start_ramp.hpp"

#include <algorithm>
#include <cmath>

namespace dorsa::engine {

StartRampDecision decide_start_ramp(const StartRampInput& in, const SafetySettings& settings) {
  StartRampDecision out;
  // Outside its range a joint is broken or its sensor is: the supervisor would cut the drive on
  // the first tick (joint_range, beyond the margin); within the margin the ramp brings it in.
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const double angle = in.measured_deg[static_cast<Eigen::Index>(j)];
    const JointLimit& r = in.range[j];
    if (!std::isfinite(angle) || angle > r.max_deg + settings.joint_limit_margin_deg ||
        angle < r.min_deg - settings.joint_limit_margin_deg) {
      out.verdict = StartRampVerdict::outside_range;
      out.joint = j;
      out.distance_deg = angle;
      return out;
    }
  }
  const JointVector delta = in.start_deg - in.measured_deg;
  Eigen::Index furthest = 0;
  out.distance_deg = delta.cwiseAbs().maxCoeff(&furthest);
  out.joint = static_cast<std::size_t>(furthest);
  if (out.distance_deg <= settings.start_ramp_tolerance_deg) return out;
  if (in.measured_posture != nullptr) {
    for (TrunkAxis axis : kTrunkAxes) {
      const double d = std::abs((*in.measured_posture)[axis] - in.start_posture[axis]);
      if (d > out.posture_distance_deg)
        out.posture_distance_deg = d, out.axis = static_cast<std::size_t>(axis);
    }
    if (out.posture_distance_deg > settings.start_ramp_max_deg) {
      out.verdict = StartRampVerdict::too_far;
      return out;
    }
    if (in.off_map_deg > settings.start_ramp_max_off_map_deg) {
      out.verdict = StartRampVerdict::off_map;
      out.joint = in.off_map_joint;
      out.distance_deg = in.off_map_deg;
      return out;
    }
  }
  out.verdict = StartRampVerdict::ramp;
  out.duration_s = settings.restart_ramp_s;
  const double share = settings.start_ramp_speed_share;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    const double allowed_deg_s =
        share * (settings.joint_speed_factor * std::abs(in.planned_peak_deg_s[i]) +
                 settings.joint_speed_margin_deg_s);
    if (allowed_deg_s <= 0.0) continue;
    const double d = 1.875 * std::abs(delta[i]) / allowed_deg_s;
    if (d > out.duration_s)
      out.duration_s = d, out.limiting = j, out.trunk = false, out.at_minimum = false;
  }
  if (in.trunk_speed_limit_deg_s > 0.0 && !in.trunk_from_column.isZero()) {
    const Eigen::Matrix<double, 3, 1> trunk_deg =
        in.trunk_from_column * delta.tail<kColumnJointCount>();
    const double allowed_deg_s = share * settings.trunk_speed_factor * in.trunk_speed_limit_deg_s;
    for (std::size_t a = 0; a < 3; ++a) {
      const double d = 1.875 * std::abs(trunk_deg[static_cast<Eigen::Index>(a)]) / allowed_deg_s;
      if (d > out.duration_s)
        out.duration_s = d, out.limiting = a, out.trunk = true, out.at_minimum = false;
    }
  }
  return out;
}

}  // namespace dorsa::engine
