#include "engine/plant/simulated_orthosis.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <utility>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <fmt/format.h>

namespace dorsa::engine {

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;
/// The factory's margin below the explicit forces' stability limit (index 1).
constexpr double kMaxStabilityIndex = 0.5;

/// Independent random streams from one seed, so that e.g. switching the noise off does not
/// change the perturbation.
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) {
  std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                         static_cast<std::uint32_t>(stream)};
  std::array<std::uint32_t, 2> out{};
  sequence.generate(out.begin(), out.end());
  return (static_cast<std::uint64_t>(out[0]) << 32) | out[1];
}

Diagnostic error_in(const std::string& path, std::string message) {
  Diagnostic d;
  d.path = path;
  d.message = std::move(message);
  return d;
}

Eigen::Map<const Eigen::Vector3d> vec3(const mjtNum* p) {
  return Eigen::Map<const Eigen::Vector3d>(p);
}

/// A site's axis (0 x, 1 y, 2 z) in the world frame (site_xmat is row-major).
Eigen::Vector3d site_axis(const mjData& d, int site, int axis) {
  const mjtNum* r = d.site_xmat + 9 * site;
  return {r[axis], r[3 + axis], r[6 + axis]};
}
Eigen::Vector3d site_z(const mjData& d, int site) {
  return site_axis(d, site, 2);
}

}  // namespace

struct SimulatedOrthosis::Parts {
  MjModelPtr model;
  std::optional<TrunkLayout> trunk_layout;
  OrthosisLayout layout;
  Body body;
  JointMotors nominal_motors;
  JointMotors plant_motors;
  NominalOrthosisModel nominal;
  SensorSettings sensors;
  JointLimits joint_range;
  PlantOptions options;
  double stability_index = 0.0;
};

SimulatedOrthosis::SimulatedOrthosis(Parts parts)
    : model_(std::move(parts.model)),
      data_(make_data(*model_)),
      layout_(parts.layout),
      trunk_layout_(parts.trunk_layout),
      body_(std::move(parts.body)),
      nominal_motors_(parts.nominal_motors),
      plant_motors_(parts.plant_motors),
      nominal_(std::move(parts.nominal)),
      sensors_(parts.sensors, parts.joint_range, parts.options.step_s,
               stream_seed(parts.options.seed, 2), parts.options.sensor_noise),
      guarding_(body_.kind == BodyKind::volunteer ? body_.guarding : std::nullopt,
                parts.options.guarding, stream_seed(parts.options.seed, 3)),
      step_s_(parts.options.step_s),
      steps_per_sample_(static_cast<std::size_t>(
          std::llround(parts.sensors.sample_period_s / parts.options.step_s))),
      stability_index_(parts.stability_index),
      jac_tip_(static_cast<std::size_t>(3 * model_->nv)),
      jac_body_(static_cast<std::size_t>(3 * model_->nv)),
      strap_preload_N_(trunk_layout_ ? parts.options.strap_preload_N : 0.0),
      faults_(parts.options.faults),
      fault_rng_(stream_seed(parts.options.seed, 4)) {
  std::stable_sort(faults_.begin(), faults_.end(),
                   [](const InjectedFault& a, const InjectedFault& b) { return a.at_s < b.at_s; });
  mj_forward(model_.get(), data_.get());
  for (std::size_t p = 0; p < kPadCount; ++p)
    pads_[p].normal_N = strap_preload_N_;
  sensors_.reset(JointVector::Zero(), pad_cells());
  frame_ = sensors_.sample(0.0);
  strike_faults();
  fault_frame(frame_);
}

void SimulatedOrthosis::strike_faults() {
  const double now = time_s();
  while (!faults_.empty() && faults_.front().at_s <= now + 1e-12) {
    const InjectedFault f = faults_.front();
    faults_.erase(faults_.begin());
    switch (f.kind) {
      case FaultKind::sensor_stuck:
        stuck_[f.target] = true;
        stuck_at_deg_[static_cast<Eigen::Index>(f.target)] =
            frame_.angle_deg[static_cast<Eigen::Index>(f.target)];
        break;
      case FaultKind::sensor_noise:
        noisy_[f.target] = true;
        break;
      case FaultKind::sensor_dropout:
        dropout_ = true;
        break;
      case FaultKind::motor_fail:
        motor_failed_[f.target] = true;
        break;
      case FaultKind::spasm:
        spasm_since_s_[f.target] = now;
        break;
      case FaultKind::pad_off:
        pad_off_[f.target] = true;
        break;
    }
  }
}

void SimulatedOrthosis::fault_frame(SensorFrame& frame) {
  std::normal_distribution<double> jump(0.0, kSensorNoise_deg);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    if (stuck_[j]) frame.angle_deg[i] = stuck_at_deg_[i];
    if (noisy_[j]) frame.angle_deg[i] += jump(fault_rng_);
  }
}

SimulatedOrthosis::~SimulatedOrthosis() = default;

void SimulatedOrthosis::advance(double dt_s) {
  if (!(dt_s > 0.0)) return;
  const double total = dt_s + carry_s_;
  const auto n = static_cast<std::uint64_t>(std::floor(total / step_s_ + 1e-9));
  carry_s_ = std::max(0.0, total - static_cast<double>(n) * step_s_);
  for (std::uint64_t i = 0; i < n; ++i)
    step();
}

void SimulatedOrthosis::step() {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  // Position- and velocity-dependent stages first, so that the motors, straps and the body's
  // muscles act on this step's state; then acceleration and integration.
  mj_step1(m, d);
  mju_zero(d->qfrc_applied, m->nv);
  apply_motors();
  if (trunk_layout_) {
    guarding_level_ = guarding_.level(time_s());
    apply_pads();
    apply_trunk();
  }
  mj_step2(m, d);
  ++steps_;
  if (health_.fault == PlantFault::none &&
      (d->warning[mjWARN_BADQACC].number > 0 || d->warning[mjWARN_BADQVEL].number > 0 ||
       d->warning[mjWARN_BADQPOS].number > 0)) {
    health_.fault = PlantFault::sensor;
    health_.detail = fmt::format(
        "the simulation diverged at t = {:.3f} s (MuJoCo found a non-finite state); every reading "
        "from then on is invalid",
        time_s());
  }
  track_sensors();
  strike_faults();
  if (steps_ % steps_per_sample_ == 0) {
    SensorFrame sampled = sensors_.sample(time_s());
    fault_frame(sampled);
    // A dropout: the frames stop coming; the last one stays, with its sequence number.
    if (!dropout_) frame_ = sampled;
    if (sensors_.saturated() && health_.fault == PlantFault::none) {
      health_.fault = PlantFault::sensor;
      health_.detail = fmt::format(
          "a potentiometer or pad sensor reads at the end of its ADC range at t = {:.3f} s",
          time_s());
    }
  }
}

void SimulatedOrthosis::displace_joints(const JointVector& offset_deg) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  JointVector angle_deg;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    d->qpos[layout_.joints[j].qpos] += offset_deg[i] * kRadPerDeg;
    angle_deg[i] = d->qpos[layout_.joints[j].qpos] * kDegPerRad;
  }
  mju_zero(d->qvel, m->nv);
  mj_forward(m, d);
  PadCellForces cells{};
  if (trunk_layout_) {
    // The straps' forces at the new pose, for the pad sensors' settled readings.
    apply_pads();
    mju_zero(d->qfrc_applied, m->nv);
    cells = pad_cells();
  }
  sensors_.reset(angle_deg, cells);
  frame_ = sensors_.sample(time_s());
}

void SimulatedOrthosis::apply_motors() {
  mjData* d = data_.get();
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const int dof = layout_.joints[j].dof;
    if (motor_failed_[j]) continue;  // an open winding: no torque, no back-EMF braking either
    d->qfrc_applied[dof] +=
        plant_motors_[j].joint_torque_N_m(duty_[static_cast<Eigen::Index>(j)], d->qvel[dof]);
  }
}

void SimulatedOrthosis::apply_pads() {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  const int nv = m->nv;
  const Eigen::Map<const Eigen::VectorXd> qvel(d->qvel, nv);
  using Jacobian = Eigen::Matrix<mjtNum, 3, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const Jacobian> j_tip(jac_tip_.data(), 3, nv);
  const Eigen::Map<const Jacobian> j_body(jac_body_.data(), 3, nv);
  Eigen::Map<Eigen::VectorXd> qfrc(d->qfrc_applied, nv);
  for (std::size_t p = 0; p < kPadCount; ++p) {
    const int tip = layout_.pad_sites[p];
    const int body = trunk_layout_->body_sites[p];
    mj_jacSite(m, d, jac_tip_.data(), nullptr, tip);
    mj_jacSite(m, d, jac_body_.data(), nullptr, body);
    const Eigen::Vector3d stretch = vec3(d->site_xpos + 3 * tip) - vec3(d->site_xpos + 3 * body);
    const Eigen::Vector3d rate = j_tip * qvel - j_body * qvel;
    const Eigen::Vector3d n = site_z(*d, body);
    const PadStrap& strap = body_.straps[p];
    // The strap pulls the body point towards the pad: stiff along the body's normal, softer
    // across it (shear of skin and strap).
    const Eigen::Vector3d stretch_n = stretch.dot(n) * n;
    const Eigen::Vector3d rate_n = rate.dot(n) * n;
    // A strap that came off (pad-off) holds nothing: no force either way.
    const Eigen::Vector3d force =
        pad_off_[p] ? Eigen::Vector3d::Zero()
                    : Eigen::Vector3d(strap.normal_N_per_m * stretch_n +
                                      strap.tangential_N_per_m * (stretch - stretch_n) +
                                      strap.normal_N_s_per_m * rate_n +
                                      strap.tangential_N_s_per_m * (rate - rate_n));
    qfrc.noalias() += j_body.transpose() * force;
    qfrc.noalias() -= j_tip.transpose() * force;
    pads_[p].stretch_m = stretch;
    pads_[p].force_on_body_N = force;
    // The pad lies on the skin (the strap holds it flat and passes no moment): its pressure
    // sensor reads the contact force along the skin's normal, whatever the arm's tip does.
    // The strapping's preload adds to what the cell reads (it presses pad and skin together
    // and is balanced by the strap around the body); a pad that came off reads nothing.
    pads_[p].normal_N = pad_off_[p] ? 0.0 : n.dot(force) + strap_preload_N_;
    // The shear the strap passes through the skin (the preload, normal, adds none).
    pads_[p].shear_x_N = site_axis(*d, body, 0).dot(force);
    pads_[p].shear_y_N = site_axis(*d, body, 1).dot(force);
  }
}

void SimulatedOrthosis::apply_trunk() {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  const TrunkLayout& t = *trunk_layout_;
  const Eigen::Vector3d gravity = vec3(m->opt.gravity);
  const double m_l = m->body_mass[t.lumbar_body];
  const double m_t = m->body_mass[t.thoracic_body];
  const Eigen::Vector3d c_l = vec3(d->xipos + 3 * t.lumbar_body);
  const Eigen::Vector3d c_t = vec3(d->xipos + 3 * t.thoracic_body);
  // The weight each level carries: everything above it, at its centre of mass.
  const std::array<double, 2> carried_kg{m_l + m_t, m_t};
  const std::array<Eigen::Vector3d, 2> carried_com{(m_l * c_l + m_t * c_t) / (m_l + m_t), c_t};
  for (std::size_t h = 0; h < kTrunkHingeCount; ++h) {
    const JointAddress& a = t.hinges[h];
    const std::size_t level = h / 3;
    const Eigen::Vector3d axis = vec3(d->xaxis + 3 * a.joint);
    const Eigen::Vector3d anchor = vec3(d->xanchor + 3 * a.joint);
    // Generalized gravity force on the hinge; the body's muscles cancel the share
    // gravity_compensation of it (a volunteer carries their own weight at every posture).
    const double gravity_torque =
        axis.dot((carried_com[level] - anchor).cross(carried_kg[level] * gravity));
    const double q = d->qpos[a.qpos];
    const double qd = d->qvel[a.dof];
    // f_ext = K_st (φ_s − φ) with φ_s upright, scaled while guarding (eq. 3's environment).
    double own = guarding_level_ *
                     (-body_.stiffness_N_m_per_rad[h] * q - body_.damping_N_m_s_per_rad[h] * qd) -
                 body_.gravity_compensation * gravity_torque;
    // A spasm (fault injection): the muscles of one axis add a torque step at both levels,
    // towards extension for flexion, to the right and clockwise for the others.
    const std::size_t trunk_axis = h % 3;
    if (spasm_since_s_[trunk_axis] >= 0.0) {
      const double rise =
          std::clamp((time_s() - spasm_since_s_[trunk_axis]) / kSpasmRise_s, 0.0, 1.0);
      own += (trunk_axis == 0 ? -1.0 : 1.0) * kSpasmTorque_N_m * rise;
    }
    own_torque_N_m_[h] = own;
    d->qfrc_applied[a.dof] += own;
  }
}

void SimulatedOrthosis::track_sensors() {
  const mjData* d = data_.get();
  JointVector angle_deg;
  for (std::size_t j = 0; j < kJointCount; ++j)
    angle_deg[static_cast<Eigen::Index>(j)] = d->qpos[layout_.joints[j].qpos] * kDegPerRad;
  sensors_.track(angle_deg, pad_cells());
}

PadCellForces SimulatedOrthosis::pad_cells() const {
  PadCellForces cells;
  for (std::size_t p = 0; p < kPadCount; ++p) {
    cells.normal_N[p] = pads_[p].normal_N;
    cells.shear_x_N[p] = pads_[p].shear_x_N;
    cells.shear_y_N[p] = pads_[p].shear_y_N;
  }
  return cells;
}

PlantTruth SimulatedOrthosis::truth() const {
  const mjData* d = data_.get();
  PlantTruth truth;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    truth.angle_deg[i] = d->qpos[layout_.joints[j].qpos] * kDegPerRad;
    truth.velocity_deg_s[i] = d->qvel[layout_.joints[j].dof] * kDegPerRad;
  }
  for (std::size_t p = 0; p < kPadCount; ++p)
    truth.pad_force_N[p] = pads_[p].force_on_body_N.norm();
  if (trunk_layout_) {
    const auto& h = trunk_layout_->hinges;
    const auto angle = [&](std::size_t k) { return d->qpos[h[k].qpos] * kDegPerRad; };
    truth.trunk.flexion_deg = angle(0) + angle(3);
    truth.trunk.side_flexion_deg = angle(1) + angle(4);
    truth.trunk.rotation_deg = angle(2) + angle(5);
  }
  return truth;
}

TrunkState SimulatedOrthosis::trunk() const {
  TrunkState state;
  if (!trunk_layout_) return state;
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  for (std::size_t h = 0; h < kTrunkHingeCount; ++h) {
    const JointAddress& a = trunk_layout_->hinges[h];
    state.angle_deg[h] = d->qpos[a.qpos] * kDegPerRad;
    state.velocity_deg_s[h] = d->qvel[a.dof] * kDegPerRad;
    state.own_torque_N_m[h] = own_torque_N_m_[h];
  }
  // Σ J_bodyᵀ f at the trunk's hinges, from the last step's strap forces.
  std::vector<mjtNum> jac(static_cast<std::size_t>(3 * m->nv));
  for (std::size_t p = 0; p < kPadCount; ++p) {
    mj_jacSite(m, d, jac.data(), nullptr, trunk_layout_->body_sites[p]);
    const Eigen::Vector3d& f = pads_[p].force_on_body_N;
    for (std::size_t h = 0; h < kTrunkHingeCount; ++h) {
      const int dof = trunk_layout_->hinges[h].dof;
      state.pad_torque_N_m[h] +=
          jac[dof] * f.x() + jac[m->nv + dof] * f.y() + jac[2 * m->nv + dof] * f.z();
    }
  }
  return state;
}

namespace {

/// Places the held body in the model: segment masses, the T12–L1 height, and the body
/// points where the pads touch in the neutral posture (the straps are fastened there).
void apply_body(mjModel& m, const TrunkLayout& t, const Body& held) {
  const auto set_segment = [&](int body, const SegmentInertia& s) {
    m.body_mass[body] = s.mass_kg;
    for (int k = 0; k < 3; ++k) {
      m.body_ipos[3 * body + k] = s.com_m[k];
      m.body_inertia[3 * body + k] = s.inertia_kg_m2[k];
    }
    m.body_iquat[4 * body] = 1.0;
    for (int k = 1; k < 4; ++k)
      m.body_iquat[4 * body + k] = 0.0;
  };
  set_segment(t.lumbar_body, held.lumbar);
  set_segment(t.thoracic_body, held.thoracic);
  m.body_pos[3 * t.thoracic_body + 0] = 0.0;
  m.body_pos[3 * t.thoracic_body + 1] = 0.0;
  m.body_pos[3 * t.thoracic_body + 2] = held.lumbar_length_m;
  // The body's stiffness is applied in apply_trunk (so that guarding can scale it).
  for (const JointAddress& h : t.hinges) {
    m.jnt_stiffness[h.joint] = 0.0;
    m.dof_damping[h.dof] = 0.0;
  }
}

void fasten_body_points(mjModel& m, const OrthosisLayout& layout, const TrunkLayout& t) {
  MjDataPtr d = make_data(m);
  mj_forward(&m, d.get());
  for (std::size_t p = 0; p < kPadCount; ++p) {
    const int site = t.body_sites[p];
    const int body = m.site_bodyid[site];
    // Neutral posture: every body frame is parallel to the world's.
    for (int k = 0; k < 3; ++k)
      m.site_pos[3 * site + k] = d->site_xpos[3 * layout.pad_sites[p] + k] - d->xpos[3 * body + k];
  }
}

void perturb(mjModel& m, const OrthosisLayout& layout, const std::optional<TrunkLayout>& trunk,
             JointMotors& motors, const PlantOptions& options) {
  std::mt19937_64 rng(stream_seed(options.seed, 1));
  const auto scale = [&](double spread) {
    if (spread <= 0.0) return 1.0;
    return std::uniform_real_distribution<double>(1.0 - spread, 1.0 + spread)(rng);
  };
  for (int b = 1; b < m.nbody; ++b) {
    if (trunk && (b == trunk->pelvis_body || b == trunk->lumbar_body || b == trunk->thoracic_body))
      continue;
    const double s = scale(options.mass_scale_spread);
    m.body_mass[b] *= s;
    for (int k = 0; k < 3; ++k)
      m.body_inertia[3 * b + k] *= s;
  }
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const int dof = layout.joints[j].dof;
    m.dof_frictionloss[dof] *= scale(options.friction_scale_spread);
    m.dof_damping[dof] *= scale(options.friction_scale_spread);
    motors[j].resistance_ohm *= scale(options.motor_spread);
    const double k = scale(options.motor_spread);
    motors[j].torque_constant_N_m_per_A *= k;
    motors[j].back_emf_V_s_per_rad *= k;
  }
}

/// The forces the plant adds by hand (the motors' back-EMF, the straps, the body's own stiffness
/// and damping) are explicit in each step, and MuJoCo's semi-implicit Euler keeps a mode of
/// stiffness k, damping c and inertia m stable while h²k/m + 2hc/m < 4. This bounds that over
/// all modes at once: (h²·λmax(M⁻¹K) + 2h·λmax(M⁻¹C))/4 with the full mass matrix M at neutral
/// and the stiffness K and damping C matrices of those forces at their strongest (guarding
/// included). 1 is the limit; the factory refuses more than kMaxStabilityIndex.
double explicit_stability_index(const mjModel& m, const OrthosisLayout& layout,
                                const std::optional<TrunkLayout>& trunk, const Body& held,
                                const JointMotors& motors) {
  MjDataPtr d = make_data(m);
  mj_forward(&m, d.get());
  const int nv = m.nv;
  Eigen::MatrixXd mass(nv, nv);
  {
    std::vector<mjtNum> dense(static_cast<std::size_t>(nv * nv));
    mj_fullM(&m, dense.data(), d->qM);
    mass = Eigen::Map<const Eigen::Matrix<mjtNum, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        dense.data(), nv, nv);
  }
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(nv, nv), c = Eigen::MatrixXd::Zero(nv, nv);
  for (std::size_t j = 0; j < kJointCount; ++j)
    c(layout.joints[j].dof, layout.joints[j].dof) += motors[j].back_emf_damping_N_m_s();
  if (trunk) {
    const double factor = held.guarding ? held.guarding->factor : 1.0;
    for (std::size_t h = 0; h < kTrunkHingeCount; ++h) {
      const int dof = trunk->hinges[h].dof;
      k(dof, dof) += factor * held.stiffness_N_m_per_rad[h];
      c(dof, dof) += factor * held.damping_N_m_s_per_rad[h];
    }
    using Jacobian = Eigen::Matrix<mjtNum, 3, Eigen::Dynamic, Eigen::RowMajor>;
    Jacobian tip(3, nv), body(3, nv);
    for (std::size_t p = 0; p < kPadCount; ++p) {
      mj_jacSite(&m, d.get(), tip.data(), nullptr, layout.pad_sites[p]);
      mj_jacSite(&m, d.get(), body.data(), nullptr, trunk->body_sites[p]);
      const Eigen::MatrixXd relative = body - tip;
      const PadStrap& s = held.straps[p];
      k += std::max(s.normal_N_per_m, s.tangential_N_per_m) * relative.transpose() * relative;
      c += std::max(s.normal_N_s_per_m, s.tangential_N_s_per_m) * relative.transpose() * relative;
    }
  }
  const auto largest = [&](const Eigen::MatrixXd& a) {
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(a, mass,
                                                                           Eigen::EigenvaluesOnly);
    return solver.eigenvalues().maxCoeff();
  };
  const double h = m.opt.timestep;
  return (h * h * largest(k) + 2.0 * h * largest(c)) / 4.0;
}

template <class T>
bool take(Result<T>& result, Diagnostics& diagnostics) {
  for (Diagnostic& d : result.diagnostics)
    diagnostics.push_back(std::move(d));
  result.diagnostics.clear();
  return result.ok();
}

}  // namespace

Result<std::unique_ptr<SimulatedOrthosis>> make_simulated_orthosis(
    const std::filesystem::path& models_dir, std::string_view body_name,
    const PlantOptions& options) {
  Result<Body> body = load_named_body(models_dir, body_name);
  if (!body.ok()) return Result<std::unique_ptr<SimulatedOrthosis>>::failure(body.diagnostics);
  return make_simulated_orthosis(models_dir, *body.value, options);
}

Result<std::unique_ptr<SimulatedOrthosis>> make_simulated_orthosis(
    const std::filesystem::path& models_dir, const Body& body, const PlantOptions& options) {
  using R = Result<std::unique_ptr<SimulatedOrthosis>>;
  Diagnostics diagnostics;
  Result<JointMotors> motors = load_joint_motors(models_dir / kMotorsFile);
  Result<SensorSettings> sensors = load_sensor_settings(models_dir / kSensorsFile);
  Result<NominalOrthosisModel> nominal = NominalOrthosisModel::load(models_dir);
  const std::filesystem::path model_file =
      models_dir / (body.kind == BodyKind::none ? kOrthosisModelFile : kPlantModelFile);
  Result<MjModelPtr> model = load_mjcf(model_file);
  // Every file's diagnostics at once, not only the first failure's: no short circuit.
  const std::array taken{take(motors, diagnostics), take(sensors, diagnostics),
                         take(nominal, diagnostics), take(model, diagnostics)};
  const bool loaded = std::all_of(taken.begin(), taken.end(), [](bool ok) { return ok; });
  if (!loaded) return R::failure(std::move(diagnostics));

  mjModel& m = **model.value;
  Result<OrthosisLayout> layout = OrthosisLayout::resolve(m, model_file.string());
  if (!take(layout, diagnostics)) return R::failure(std::move(diagnostics));
  std::optional<TrunkLayout> trunk_layout;
  if (body.kind != BodyKind::none) {
    Result<TrunkLayout> t = TrunkLayout::resolve(m, model_file.string());
    if (!take(t, diagnostics)) return R::failure(std::move(diagnostics));
    trunk_layout = *t.value;
  }

  const auto check_spread = [&](double spread, std::string_view what) {
    if (!(spread >= 0.0 && spread < 0.9))
      diagnostics.push_back(error_in(
          "PlantOptions", fmt::format("{} is {}: a spread must be in [0, 0.9)", what, spread)));
  };
  check_spread(options.mass_scale_spread, "mass_scale_spread");
  check_spread(options.friction_scale_spread, "friction_scale_spread");
  check_spread(options.motor_spread, "motor_spread");
  if (has_errors(diagnostics)) return R::failure(std::move(diagnostics));

  const double sample_steps = sensors.value->sample_period_s / options.step_s;
  if (!(options.step_s > 0.0 && options.step_s <= sensors.value->sample_period_s) ||
      std::abs(sample_steps - std::round(sample_steps)) > 1e-6) {
    diagnostics.push_back(
        error_in((models_dir / kSensorsFile).string(),
                 fmt::format("the plant step ({} s) must divide the sensors' sample period ({} s)",
                             options.step_s, sensors.value->sample_period_s)));
    return R::failure(std::move(diagnostics));
  }

  // Each potentiometer must stay inside its electrical travel over the joint's whole range.
  JointLimits range{};
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const int joint = layout.value->joints[j].joint;
    range[j] = {m.jnt_range[2 * joint] * kDegPerRad, m.jnt_range[2 * joint + 1] * kDegPerRad};
    const double travel = (range[j].max_deg - range[j].min_deg) *
                          sensors.value->pot_turns_per_joint_turn[static_cast<Eigen::Index>(j)];
    if (travel > sensors.value->pot_travel_deg)
      diagnostics.push_back(error_in(
          (models_dir / kSensorsFile).string(),
          fmt::format("joint {}'s range of {:.0f} deg turns its potentiometer {:.0f} deg, beyond "
                      "its {:.0f} deg of electrical travel: lower its gear ratio",
                      kJointNames[j], range[j].max_deg - range[j].min_deg, travel,
                      sensors.value->pot_travel_deg)));
  }
  if (has_errors(diagnostics)) return R::failure(std::move(diagnostics));

  m.opt.timestep = options.step_s;
  JointMotors plant_motors = *motors.value;
  if (trunk_layout) apply_body(m, *trunk_layout, body);
  perturb(m, *layout.value, trunk_layout, plant_motors, options);
  {
    MjDataPtr scratch = make_data(m);
    mj_setConst(&m, scratch.get());
  }
  if (trunk_layout) fasten_body_points(m, *layout.value, *trunk_layout);
  // Refuse a plant whose explicit forces would make it diverge at this step (half the limit).
  const double stability =
      explicit_stability_index(m, *layout.value, trunk_layout, body, plant_motors);
  if (stability > kMaxStabilityIndex) {
    diagnostics.push_back(error_in(
        body.path,
        fmt::format("this body is too light for its straps' stiffness and damping at a {} s plant "
                    "step (stability index {:.2f}, at most {}): use a smaller step, lighter "
                    "damping or a heavier body",
                    options.step_s, stability, kMaxStabilityIndex)));
    return R::failure(std::move(diagnostics));
  }

  SimulatedOrthosis::Parts parts{std::move(*model.value),
                                 trunk_layout,
                                 *layout.value,
                                 body,
                                 *motors.value,
                                 plant_motors,
                                 std::move(*nominal.value),
                                 *sensors.value,
                                 range,
                                 options,
                                 stability};
  return R::success(std::make_unique<SimulatedOrthosis>(std::move(parts)), std::move(diagnostics));
}

}  // namespace dorsa::engine
