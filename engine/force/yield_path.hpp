// Eq. 4's Δ lives in trunk posture space; the reference it gives way to must stay on the
// kinematic map's pad-keeping path: θ* = θ*_plan + Q(ψ_plan + Δ) − Q(ψ_plan), not its
// linearization θ*_plan + (∂Θ/∂ψ)·Δ. The map is not affine (the arms' inverse kinematics), and
// a linearized Δ of 10–30° — the size a firm body asks for — puts the shoulder arms 0.6–3° off
// the path (measured on `lumbar-mobilisation-b`, docs/force.md): the pads slide on the skin,
// the strap shear grows as the yield gives way, the yield answers with more Δ, and the pad
// reaches the supervisor's stop. Along the map, giving way relieves every pad.
#pragma once

#include "dsl/plan/joints.hpp"
#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/posture.hpp"
#include "engine/force/impedance_yield.hpp"
#include "engine/trajectory/posture_jacobian.hpp"

namespace dorsa::engine {

class YieldPath {
 public:
  /// Below this |Δ| (every axis) the linearization is exact to 1e-6° and the map is not
  /// evaluated: outside a yield the loop costs nothing more.
  static constexpr double kLinearBelow_deg = 0.01;

  /// One tick, the joint offset to add to the plan's reference: Δ (with its rates) at the plan's
  /// posture ψ_plan; `jacobian` is ∂Θ/∂ψ near ψ_plan + Δ. The offset is exact on the map; its
  /// velocity is the offset's change over the tick (which carries the plan's own motion through the
  /// map's curvature, (G(ψ+Δ) − G(ψ))·ψ̇); the acceleration feedforward is G·Δ'' (the curvature's
  /// share is second order). Two evaluations of the map a tick while |Δ| ≥ kLinearBelow_deg; no
  /// allocation.
  void step(const KinematicMap& map, const TrunkPosture& plan_posture, const ImpedanceState& delta,
            const PostureJacobian& jacobian, double dt_s, JointVector& offset_deg,
            JointVector& velocity_deg_s, JointVector& acceleration_deg_s2);

  /// Afresh (no previous offset): after an abandon, a restart, or when the yield is reset.
  void reset() { have_last_ = false; }

 private:
  JointVector last_offset_deg_ = JointVector::Zero();
  bool have_last_ = false;
};

}  // namespace dorsa::engine
