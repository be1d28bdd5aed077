// The hybrid force part of §2.3 each tick: while every pad is well inside its limit, pure
// position tracking; once a pad's tared force passes yield_fraction·F⁺, its excess becomes a
// generalized force on the trunk axes and the reference yields through eq. 4; plan time slows
// as the worst pad nears its limit; held near the limit too long, the movement is abandoned.
//
// Why trunk posture space: the pads' 6 forces and the 23 joints are over-determined (the 23
// motors drive far fewer degrees of freedom through the pads, CONTROL-NOTES), and a joint-space
// yield would break the kinematic consistency the pads need. Three posture axes are the
// degrees of freedom the patient's trunk really has; the offset is mapped back to the joints by
// the kinematic map's Jacobian, so the yielded reference stays on the pad-keeping path.
#pragma once

#include <cstddef>

#include <Eigen/Core>

#include "dsl/plan/joints.hpp"
#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/pads.hpp"
#include "engine/force/force_settings.hpp"
#include "engine/force/impedance_yield.hpp"
#include "engine/force/yield_path.hpp"
#include "engine/trajectory/posture_jacobian.hpp"

namespace dorsa::engine {

/// ∂τ_r/∂F: the joint torque per newton of each pad's reading (τ_r = Jᵀ f_ext, eq. 1), metres.
using PadTorqueArms =
    Eigen::Matrix<double, static_cast<int>(kJointCount), static_cast<int>(kPadCount)>;

/// The excess of each pad's force magnitude over fraction·limit (0 inside), with the sign of its
/// normal interaction force: the excess is applied along the pad's normal, the one direction whose
/// torque arm the nominal model knows (NominalTerms::pad_torque_arm_m).
PadForces yield_excess_N(const PadForces& normal_N, const PadForces& magnitude_N,
                         const PadForces& limit_N, double fraction);
/// The same when the cells read the normal only (magnitude = |normal|).
PadForces yield_excess_N(const PadForces& normal_N, const PadForces& limit_N, double fraction);

/// The generalized force on the trunk axes of pad forces, by virtual work: (∂Θ/∂ψ)ᵀ τ_r with
/// τ_r = Σ_p arm_p F_p (eq. 1). N·m per axis: the torque about the axis per radian of posture.
PostureVector generalized_force_N_m(const PadForces& force_N, const PadTorqueArms& arms_m,
                                    const PostureJacobian& jacobian);

struct ForceYieldInput {
  const PadForces& interaction_force_N;  ///< normal reading − tare (SafetySupervisor)
  /// ‖reading − tare‖ of normal and shear together, what the supervisor limits (three-axis
  /// cells); the same as |interaction_force_N| on normal-only cells.
  const PadForces& interaction_magnitude_N;
  const PadForces& force_limit_N;         ///< F⁺ of the segment
  const PadTorqueArms& pad_torque_arm_m;  ///< at the measured posture (NominalTerms)
  const PostureJacobian& jacobian;        ///< near the yielded posture ψ_plan + Δ
  double dt_s = 0.01;
  /// With a map, Δ reaches the joints along it (yield_path.hpp): θ*_plan + Q(ψ_plan + Δ) −
  /// Q(ψ_plan). Without, through `jacobian` alone (exact for an affine map).
  const KinematicMap* map = nullptr;
  TrunkPosture plan_posture{};
};

struct ForceYieldOutput {
  JointVector offset_deg = JointVector::Zero();  ///< Δ in joints, added to the reference
  JointVector velocity_deg_s = JointVector::Zero();
  JointVector acceleration_deg_s2 = JointVector::Zero();
  /// Plan time may run at most this share of real time (1: full speed, 0: stands still).
  double rate_ceiling = 1.0;
  bool engaged = false;  ///< some pad beyond the yield threshold this tick
  bool abandon = false;  ///< held at the limit too long: abandon the movement (once)
  bool bounded = false;  ///< the yield reached max_yield_deg: it cannot give way further
  std::size_t worst_pad = 0;
  double worst_share = 0.0;  ///< |F| / F⁺ of the worst pad
  double worst_N = 0.0;
  double held_s = 0.0;  ///< time at or above stall_fraction since every pad was last inside
                        ///< the yield threshold
};

class ForceYield {
 public:
  explicit ForceYield(const ForceSettings& settings);

  /// One tick. No allocation.
  ForceYieldOutput step(const ForceYieldInput& input);

  /// Δ = 0, timers afresh (after an abandon's return or a restart).
  void reset();

  /// An episode lasts from the first tick beyond the yield threshold until every pad has been
  /// back under it, with Δ at rest, for 0.5 s.
  [[nodiscard]] bool in_episode() const { return in_episode_; }
  [[nodiscard]] const ImpedanceState& state() const { return impedance_.state(); }
  [[nodiscard]] double peak_offset_deg() const { return peak_offset_deg_; }
  [[nodiscard]] const ForceSettings& settings() const { return settings_; }

 private:
  ForceSettings settings_;
  ImpedanceYield impedance_;
  YieldPath path_;
  bool in_episode_ = false;
  bool abandoned_ = false;
  double held_s_ = 0.0;
  double quiet_s_ = 0.0;
  double peak_offset_deg_ = 0.0;
};

}  // namespace dorsa::engine
