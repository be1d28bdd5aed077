// The nominal model the controllers use (eq. 11): the orthosis alone with its nominal masses
// (models/orthosis.xml as written), evaluated at what the sensors and differentiators report —
// never at the plant's truth — to give each joint's M_ii, bias and patient torque.
#pragma once

#include <filesystem>
#include <vector>

#include "dsl/plan/diagnostic.hpp"
#include "dsl/plan/joints.hpp"
#include "dsl/plan/pads.hpp"
#include "engine/model/nominal_model.hpp"
#include "engine/model/nominal_terms.hpp"
#include "engine/plant/mujoco_model.hpp"
#include "engine/plant/orthosis_layout.hpp"

namespace dorsa::engine {

/// Sign convention (eq. 1): M q̈ + bias = τ_motor + τ_r.
///  - inertia_kg_m2: the diagonal of M, rotor inertia N²·J_m included (the MJCF's armature);
///  - bias_N_m: gravity, Coriolis and centrifugal torques minus the passive (joint damping)
///    torques, MuJoCo's qfrc_bias − qfrc_passive; the gear's Coulomb friction is not in it (its
///    sign needs the true speed; it is the controllers' unknown ξ);
///  - patient_N_m: τ_r = Σ_pads J_padᵀ·(−F_pad·s_pad), the torque the patient's measured pad
///    forces put on the joints. F_pad is a pad sensor's reading, + when the pad presses into the
///    body (the body pushes the pad back along −s), s_pad the sensor's axis from the pad into the
///    body: the skin's normal under the pad as the orthosis knows it (the z axis of the
///    pad_normal_ site on the arm's mount, orthosis_layout.hpp); J_pad the pad point's
///    translational Jacobian. Only the normal component: a shear force at a pad is not
///    compensated (docs/force.md). The shear channels' arms, along the same site's x and y
///    axes, are in pad_shear_x_arm_m / pad_shear_y_arm_m for eq. 5's identification.
/// Not thread-safe: evaluate() works in its own scratch mjData (one model per control loop).
class NominalOrthosisModel final : public NominalModel {
 public:
  /// models_dir/orthosis.xml.
  [[nodiscard]] static Result<NominalOrthosisModel> load(const std::filesystem::path& models_dir);

  /// No allocation.
  void evaluate(const JointVector& angle_deg, const JointVector& velocity_deg_s,
                const PadForces& pad_force_N, NominalTerms& out) override;
  [[nodiscard]] NominalTerms evaluate(const JointVector& angle_deg,
                                      const JointVector& velocity_deg_s,
                                      const PadForces& pad_force_N);

  [[nodiscard]] const mjModel& model() const { return *model_; }
  [[nodiscard]] const OrthosisLayout& layout() const { return layout_; }

 private:
  NominalOrthosisModel(MjModelPtr model, OrthosisLayout layout);

  MjModelPtr model_;
  MjDataPtr data_;
  OrthosisLayout layout_;
  std::vector<mjtNum> jacobian_;  ///< 3 × nv
};

}  // namespace dorsa::engine
