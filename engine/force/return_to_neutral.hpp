// An abandoned movement goes back to neutral (posture 0, 0, 0) the way continuous-passive-motion
// devices reverse at a load threshold: at once, gently, along a minimum-jerk profile that starts
// and ends at rest. The path is in trunk posture space, through the kinematic map, so that the
// pads stay on the body all the way (a straight line in joint space would not: CONTROL-NOTES).
#pragma once

#include "dsl/plan/joints.hpp"
#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/posture.hpp"

namespace dorsa::engine {

class ReturnToNeutral {
 public:
  /// From the reference the orthosis was following, `from_joints_deg`, which is the map of
  /// `from_posture` plus a residual (the yield's linearized offset): the residual fades with the
  /// same profile, so the first sample is exactly `from_joints_deg` and the last Q(neutral).
  void begin(const KinematicMap& map, const TrunkPosture& from_posture,
             const JointVector& from_joints_deg, double duration_s);

  /// θ(t) = Q(λ ψ₀) + λ r, λ = 1 − s(t/d), s = 10u³ − 15u⁴ + 6u⁵; θ̇ and θ̈ by the chain rule with
  /// dQ(λψ₀)/dλ and d²Q/dλ² from central differences (three evaluations of Q a tick).
  void sample(double elapsed_s, JointVector& position_deg, JointVector& velocity_deg_s,
              JointVector& acceleration_deg_s2) const;

  [[nodiscard]] bool done(double elapsed_s) const { return elapsed_s >= duration_s_ - 1e-12; }
  [[nodiscard]] double duration_s() const { return duration_s_; }
  [[nodiscard]] const TrunkPosture& from_posture() const { return from_; }

  /// The duration of a return from `posture` whose minimum-jerk peak speed (1.875·distance/d) is
  /// `peak_speed_deg_s` on the farthest axis, and at least min_s.
  [[nodiscard]] static double duration_for(const TrunkPosture& posture, double peak_speed_deg_s,
                                           double min_s);

 private:
  const KinematicMap* map_ = nullptr;
  TrunkPosture from_;
  JointVector residual_deg_ = JointVector::Zero();
  double duration_s_ = 1.0;
};

}  // namespace dorsa::engine
