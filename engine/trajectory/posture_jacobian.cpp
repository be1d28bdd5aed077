#include "engine/trajectory/posture_jacobian.hpp"

namespace dorsa::engine {

PostureJacobian posture_jacobian(const KinematicMap& map, const TrunkPosture& posture,
                                 double step_deg) {
  PostureJacobian jacobian;
  for (const TrunkAxis axis : kTrunkAxes) {
    TrunkPosture ahead = posture;
    TrunkPosture behind = posture;
    ahead[axis] += step_deg;
    behind[axis] -= step_deg;
    jacobian.col(static_cast<Eigen::Index>(axis)) =
        (map.joints_deg(ahead) - map.joints_deg(behind)) / (2.0 * step_deg);
  }
  return jacobian;
}

}  // namespace dorsa::engine
