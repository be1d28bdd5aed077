#include "engine/force/yield_path.hpp"

namespace dorsa::engine {

void YieldPath::step(const KinematicMap& map, const TrunkPosture& plan_posture,
                     const ImpedanceState& delta, const PostureJacobian& jacobian, double dt_s,
                     JointVector& offset_deg, JointVector& velocity_deg_s,
                     JointVector& acceleration_deg_s2) {
  const PostureVector& d = delta.offset_deg;
  if (d.cwiseAbs().maxCoeff() < kLinearBelow_deg) {
    offset_deg = jacobian * d;
  } else {
    const TrunkPosture yielded{plan_posture.flexion_deg + d[0],
                               plan_posture.side_flexion_deg + d[1],
                               plan_posture.rotation_deg + d[2]};
    // The difference of two exact solutions: at Δ → 0 it tends to G·Δ, so the switch from the
    // linear branch does not step the reference (by less than 1e-6°).
    offset_deg = map.joints_deg(yielded) - map.joints_deg(plan_posture);
  }
  velocity_deg_s = have_last_ && dt_s > 0.0 ? ((offset_deg - last_offset_deg_) / dt_s).eval()
                                            : (jacobian * delta.rate_deg_s).eval();
  acceleration_deg_s2 = jacobian * delta.acceleration_deg_s2;
  last_offset_deg_ = offset_deg;
  have_last_ = true;
}

}  // namespace dorsa::engine
