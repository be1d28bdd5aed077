// The yield's posture offset reaches the joints along the pad-keeping map itself: on the
// orthosis's inverse-kinematics map, at the size of Δ a firm body asks for, the linearization
// G·Δ leaves the shoulder arms degrees off the path, which YieldPath does not.
#include "engine/force/yield_path.hpp"

#include <gtest/gtest.h>

#include "engine/plant/pad_consistent_kinematic_map.hpp"

namespace dorsa::engine {
namespace {

const PadConsistentKinematicMap& pad_map() {
  static const PadConsistentKinematicMap m =
      std::move(*PadConsistentKinematicMap::load(std::string(DORSA_SOURCE_DIR) + "/models").value);
  return m;
}

TrunkPosture plus(const TrunkPosture& p, const PostureVector& d) {
  return {p.flexion_deg + d[0], p.side_flexion_deg + d[1], p.rotation_deg + d[2]};
}

TEST(YieldPath, AYieldStaysOnThePadKeepingPathWhereItsLinearizationLeavesIt) {
  const TrunkPosture plan{44.3, 0.0, 9.84};  // lumbar-mobilisation-b's last combined movement
  const PostureJacobian g = posture_jacobian(pad_map(), plan);
  ImpedanceState delta;
  delta.offset_deg = PostureVector{-24.0, -0.2, -6.6};
  delta.rate_deg_s = PostureVector{-3.0, 0.0, 0.5};
  YieldPath path;
  JointVector offset, velocity, acceleration;
  path.step(pad_map(), plan, delta, g, 0.01, offset, velocity, acceleration);
  const JointVector exact = pad_map().joints_deg(plus(plan, delta.offset_deg));
  const JointVector on_plan = pad_map().joints_deg(plan);
  EXPECT_LT((on_plan + offset - exact).cwiseAbs().maxCoeff(), 1e-9);
  // What the linearization would command instead: measured 2.5° on theta12 at this Δ.
  EXPECT_GT((on_plan + g * delta.offset_deg - exact).cwiseAbs().maxCoeff(), 1.0);
  // Without a previous tick the velocity is G·Δ'; then it is the offset's change over the tick.
  EXPECT_LT((velocity - g * delta.rate_deg_s).cwiseAbs().maxCoeff(), 1e-12);
  ImpedanceState next = delta;
  next.offset_deg += 0.01 * delta.rate_deg_s;
  const TrunkPosture plan_next{plan.flexion_deg + 0.02, 0.0, plan.rotation_deg};
  JointVector offset2;
  path.step(pad_map(), plan_next, next, g, 0.01, offset2, velocity, acceleration);
  EXPECT_LT((velocity - (offset2 - offset) / 0.01).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((acceleration - g * next.acceleration_deg_s2).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(YieldPath, ATinyYieldIsItsLinearizationAndASwitchDoesNotStep) {
  const TrunkPosture plan{20.0, 0.0, 0.0};
  const PostureJacobian g = posture_jacobian(pad_map(), plan);
  ImpedanceState below;
  below.offset_deg = PostureVector{-0.99 * YieldPath::kLinearBelow_deg, 0.0, 0.0};
  ImpedanceState above;
  above.offset_deg = PostureVector{-1.01 * YieldPath::kLinearBelow_deg, 0.0, 0.0};
  YieldPath path;
  JointVector a, b, v, acc;
  path.step(pad_map(), plan, below, g, 0.01, a, v, acc);
  EXPECT_LT((a - g * below.offset_deg).cwiseAbs().maxCoeff(), 1e-15);
  path.step(pad_map(), plan, above, g, 0.01, b, v, acc);
  // Across the switch the offset moves as the linearization says, to well under a micro-degree
  // beside the ADC's 0.06°: no step.
  EXPECT_LT((b - a - g * (above.offset_deg - below.offset_deg)).cwiseAbs().maxCoeff(), 1e-6);
}

}  // namespace
}  // namespace dorsa::engine
