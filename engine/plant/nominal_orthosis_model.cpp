#include "engine/plant/nominal_orthosis_model.hpp"

#include <numbers>
#include <utility>

namespace dorsa::engine {

namespace {
constexpr double kRadPerDeg = std::numbers::pi / 180.0;
}

Result<NominalOrthosisModel> NominalOrthosisModel::load(const std::filesystem::path& models_dir) {
  const std::filesystem::path file = models_dir / kOrthosisModelFile;
  Result<MjModelPtr> model = load_mjcf(file);
  if (!model.ok()) return Result<NominalOrthosisModel>::failure(std::move(model.diagnostics));
  Result<OrthosisLayout> layout = OrthosisLayout::resolve(**model.value, file.string());
  if (!layout.ok()) return Result<NominalOrthosisModel>::failure(std::move(layout.diagnostics));
  return Result<NominalOrthosisModel>::success(
      NominalOrthosisModel{std::move(*model.value), *layout.value});
}

NominalOrthosisModel::NominalOrthosisModel(MjModelPtr model, OrthosisLayout layout)
    : model_(std::move(model)),
      data_(make_data(*model_)),
      layout_(layout),
      jacobian_(static_cast<std::size_t>(3 * model_->nv)) {}

void NominalOrthosisModel::evaluate(const JointVector& angle_deg, const JointVector& velocity_deg_s,
                                    const PadForces& pad_force_N, NominalTerms& out) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    d->qpos[layout_.joints[j].qpos] = angle_deg[i] * kRadPerDeg;
    d->qvel[layout_.joints[j].dof] = velocity_deg_s[i] * kRadPerDeg;
  }
  // Only the stages these terms need: positions, composite inertia (M with armature), velocities,
  // passive forces and the recursive Newton–Euler bias at zero acceleration.
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_crb(m, d);
  mj_comVel(m, d);
  mj_passive(m, d);
  mj_rne(m, d, 0, d->qfrc_bias);

  for (std::size_t j = 0; j < kJointCount; ++j) {
    const int dof = layout_.joints[j].dof;
    const auto i = static_cast<Eigen::Index>(j);
    out.inertia_kg_m2[i] = d->qM[m->dof_Madr[dof]];
    out.bias_N_m[i] = d->qfrc_bias[dof] - d->qfrc_passive[dof];
    out.patient_N_m[i] = 0.0;
  }
  // Every pad's arms, whatever it reads: a tared normal channel reads exactly 0 whenever its ADC
  // sits on the tare's count, while the shear channels may not.
  for (std::size_t p = 0; p < kPadCount; ++p) {
    mj_jacSite(m, d, jacobian_.data(), nullptr, layout_.pad_sites[p]);
    // Row-major: the site's axes are columns 0 (x), 1 (y), 2 (z, the normal into the body).
    // The torque per newton of each channel's reading, −J_padᵀ a for its axis a (eq. 1).
    const mjtNum* frame = d->site_xmat + 9 * layout_.pad_normal_sites[p];
    const int nv = m->nv;
    const auto column = static_cast<Eigen::Index>(p);
    const auto arm = [&](int dof, int axis) {
      return -(jacobian_[dof] * frame[axis] + jacobian_[nv + dof] * frame[3 + axis] +
               jacobian_[2 * nv + dof] * frame[6 + axis]);
    };
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const int dof = layout_.joints[j].dof;
      const auto i = static_cast<Eigen::Index>(j);
      out.pad_torque_arm_m(i, column) = arm(dof, 2);
      out.pad_shear_x_arm_m(i, column) = arm(dof, 0);
      out.pad_shear_y_arm_m(i, column) = arm(dof, 1);
      out.patient_N_m[i] += out.pad_torque_arm_m(i, column) * pad_force_N[p];
    }
  }
}

NominalTerms NominalOrthosisModel::evaluate(const JointVector& angle_deg,
                                            const JointVector& velocity_deg_s,
                                            const PadForces& pad_force_N) {
  NominalTerms terms;
  evaluate(angle_deg, velocity_deg_s, pad_force_N, terms);
  return terms;
}

}  // namespace dorsa::engine
