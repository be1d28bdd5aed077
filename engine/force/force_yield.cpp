#include "engine/force/force_yield.hpp"

#include <algorithm>
#include <cmath>

namespace dorsa::engine {

PadForces yield_excess_N(const PadForces& normal_N, const PadForces& magnitude_N,
                         const PadForces& limit_N, double fraction) {
  PadForces excess{};
  for (std::size_t p = 0; p < kPadCount; ++p) {
    const double threshold = fraction * limit_N[p];
    // By magnitude, as the supervisor judges it (‖F_ext‖ ≤ F⁺, §2.3): a strap pulling the body
    // loads it as much as a pad pressing, and its virtual work has the normal reading's sign.
    if (magnitude_N[p] > threshold)
      excess[p] = std::copysign(magnitude_N[p] - threshold, normal_N[p]);
  }
  return excess;
}

PadForces yield_excess_N(const PadForces& normal_N, const PadForces& limit_N, double fraction) {
  PadForces magnitude{};
  for (std::size_t p = 0; p < kPadCount; ++p)
    magnitude[p] = std::abs(normal_N[p]);
  return yield_excess_N(normal_N, magnitude, limit_N, fraction);
}

PostureVector generalized_force_N_m(const PadForces& force_N, const PadTorqueArms& arms_m,
                                    const PostureJacobian& jacobian) {
  Eigen::Matrix<double, static_cast<int>(kPadCount), 1> f;
  for (std::size_t p = 0; p < kPadCount; ++p)
    f[static_cast<Eigen::Index>(p)] = force_N[p];
  // τ_r = Jᵀ f_ext (eq. 1), then the virtual work of τ_r over a posture change δψ is
  // τ_rᵀ (∂Θ/∂ψ) δψ: the generalized force is (∂Θ/∂ψ)ᵀ τ_r. ∂Θ/∂ψ in deg/deg is rad/rad, so
  // the result is N·m about each axis.
  return axis_torques_N_m(jacobian, arms_m * f);
}

ForceYield::ForceYield(const ForceSettings& settings)
    : settings_(settings),
      impedance_(
          ImpedanceParameters{settings.inertia_N_m_s2_per_deg, settings.damping_N_m_s_per_deg,
                              settings.stiffness_N_m_per_deg},
          settings.max_yield_deg) {}

void ForceYield::reset() {
  impedance_.reset();
  path_.reset();
  in_episode_ = false;
  abandoned_ = false;
  held_s_ = 0.0;
  quiet_s_ = 0.0;
  peak_offset_deg_ = 0.0;
}

ForceYieldOutput ForceYield::step(const ForceYieldInput& in) {
  ForceYieldOutput out;
  for (std::size_t p = 0; p < kPadCount; ++p) {
    const double share =
        in.force_limit_N[p] > 0.0 ? in.interaction_magnitude_N[p] / in.force_limit_N[p] : 0.0;
    if (share > out.worst_share) {
      out.worst_share = share;
      out.worst_pad = p;
      out.worst_N = in.interaction_magnitude_N[p];
    }
  }
  if (!settings_.yield) return out;

  const PadForces excess = yield_excess_N(in.interaction_force_N, in.interaction_magnitude_N,
                                          in.force_limit_N, settings_.yield_fraction);
  out.engaged = out.worst_share > settings_.yield_fraction;
  // Eq. 4 with f_ext the excess's generalized force: inside the threshold f_ext = 0 and Δ
  // relaxes back to the plan along the same impedance.
  const PostureVector force_N_m =
      out.engaged ? generalized_force_N_m(excess, in.pad_torque_arm_m, in.jacobian)
                  : PostureVector::Zero();
  out.bounded = impedance_.step(force_N_m, in.dt_s);
  const ImpedanceState& s = impedance_.state();
  // Δ in posture degrees to the joints: along the map where there is one (a linearized Δ of
  // 10–30° slides the pads on the skin, yield_path.hpp), else (∂Θ/∂ψ)·Δ and its rates.
  if (in.map != nullptr) {
    path_.step(*in.map, in.plan_posture, s, in.jacobian, in.dt_s, out.offset_deg,
               out.velocity_deg_s, out.acceleration_deg_s2);
  } else {
    out.offset_deg = in.jacobian * s.offset_deg;
    out.velocity_deg_s = in.jacobian * s.rate_deg_s;
    out.acceleration_deg_s2 = in.jacobian * s.acceleration_deg_s2;
  }

  // Plan time: full speed up to the yield threshold, standing still from the stall threshold
  // (linear in between): the movement does not push further into a pad near its limit, and
  // goes on by itself once the force falls.
  const double span = settings_.stall_fraction - settings_.yield_fraction;
  out.rate_ceiling =
      std::clamp(1.0 - (out.worst_share - settings_.yield_fraction) / span, 0.0, 1.0);

  if (out.engaged && !in_episode_) in_episode_ = true, peak_offset_deg_ = 0.0;
  if (in_episode_) {
    peak_offset_deg_ = std::max(peak_offset_deg_, s.offset_deg.cwiseAbs().maxCoeff());
    // Held: the time at the stall threshold since the forces last fell under the yield
    // threshold (an elastic body hovering at the stall counts on; a released pad starts afresh).
    if (out.worst_share >= settings_.stall_fraction) held_s_ += in.dt_s;
    if (!out.engaged) held_s_ = 0.0;
    // The episode ends once the forces have stayed under the threshold with Δ at rest for
    // 0.5 s: a force hovering at the threshold is one episode, not one a tick.
    quiet_s_ = !out.engaged && impedance_.at_rest(0.05, 0.05) ? quiet_s_ + in.dt_s : 0.0;
    if (quiet_s_ >= 0.5) in_episode_ = false, quiet_s_ = 0.0;
  }
  out.held_s = held_s_;
  if (held_s_ > settings_.abandon_after_s && !abandoned_) {
    out.abandon = true;
    abandoned_ = true;
  }
  return out;
}

}  // namespace dorsa::engine
