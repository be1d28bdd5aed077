#include "engine/plant/pad_consistent_kinematic_map.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "engine/plant/mujoco_model.hpp"
#include "engine/plant/orthosis_layout.hpp"

namespace dorsa::engine {

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

/// A pad is on its body point when closer than this (1 nm: the ADC resolves 1e-3 rad on a 0.2 m
/// link, 0.2 mm).
constexpr double kTolerance_m = 1e-9;
constexpr int kMaxIterations = 30;
/// Steps of the continuation from neutral, used only if Newton from the first-order guess fails.
constexpr int kContinuationSteps = 12;
/// Largest change of one arm joint per Newton step: keeps the iteration on the elbow-up branch.
constexpr double kMaxStep_rad = 0.25;
/// Levenberg damping of the 3×3 normal equations, m²: negligible away from singularity.
constexpr double kDamping_m2 = 1e-12;

}  // namespace

struct PadConsistentKinematicMap::Solver {
  MjModelPtr model;
  MjDataPtr data;
  OrthosisLayout layout;
  TrunkLayout trunk;
  std::vector<mjtNum> jacobian;
  std::mutex mutex;
};

Result<PadConsistentKinematicMap> PadConsistentKinematicMap::load(
    const std::filesystem::path& models_dir) {
  using R = Result<PadConsistentKinematicMap>;
  Result<LinearKinematicMap> linear = load_linear_kinematic_map(models_dir / kKinematicMapFileName);
  if (!linear.ok()) return R::failure(std::move(linear.diagnostics));
  const std::filesystem::path file = models_dir / kPlantModelFile;
  Result<MjModelPtr> model = load_mjcf(file);
  if (!model.ok()) return R::failure(std::move(model.diagnostics));
  Result<OrthosisLayout> layout = OrthosisLayout::resolve(**model.value, file.string());
  if (!layout.ok()) return R::failure(std::move(layout.diagnostics));
  Result<TrunkLayout> trunk = TrunkLayout::resolve(**model.value, file.string());
  if (!trunk.ok()) return R::failure(std::move(trunk.diagnostics));

  auto solver = std::make_unique<Solver>();
  solver->data = make_data(**model.value);
  solver->model = std::move(*model.value);
  solver->layout = *layout.value;
  solver->trunk = *trunk.value;
  solver->jacobian.resize(static_cast<std::size_t>(3 * solver->model->nv));
  return R::success(PadConsistentKinematicMap{std::move(*linear.value), std::move(solver)},
                    std::move(linear.diagnostics));
}

PadConsistentKinematicMap::PadConsistentKinematicMap(LinearKinematicMap linear,
                                                     std::unique_ptr<Solver> solver)
    : linear_(std::move(linear)), solver_(std::move(solver)) {}

PadConsistentKinematicMap::PadConsistentKinematicMap(PadConsistentKinematicMap&&) noexcept =
    default;
PadConsistentKinematicMap& PadConsistentKinematicMap::operator=(
    PadConsistentKinematicMap&&) noexcept = default;
PadConsistentKinematicMap::~PadConsistentKinematicMap() = default;

std::array<double, 6> PadConsistentKinematicMap::trunk_hinges_deg(
    const TrunkPosture& posture) const {
  // The trunk bends at the column's levels by the column's angles (docs/kinematics.md, "The
  // column").
  const JointVector q = linear_.joints_deg(posture);
  const auto alpha = [&](std::size_t k) {
    return q[static_cast<Eigen::Index>(column_joint_index(k))];
  };
  return {alpha(1), alpha(2), 0.0, alpha(3), alpha(4), alpha(5)};
}

namespace {

/// Newton's method on the six arms at once (each a 3×3 problem: its pad's position in its three
/// joints), for a column and trunk already written into d. `q` holds the arms' start and ends
/// with the solution; returns the largest residual and adds the iterations done.
double solve_arms(const mjModel& m, mjData& d, const OrthosisLayout& layout,
                  const TrunkLayout& trunk, std::vector<mjtNum>& jac, JointVector& q_deg,
                  int& iterations) {
  double worst = 0.0;
  const int nv = m.nv;
  for (int it = 0; it <= kMaxIterations; ++it) {
    for (std::size_t j = 0; j < kArmCount * kJointsPerArm; ++j)
      d.qpos[layout.joints[j].qpos] = q_deg[static_cast<Eigen::Index>(j)] * kRadPerDeg;
    mj_kinematics(&m, &d);
    mj_comPos(&m, &d);
    worst = 0.0;
    std::array<Eigen::Vector3d, kArmCount> residual;
    for (std::size_t arm = 0; arm < kArmCount; ++arm) {
      const int tip = layout.pad_sites[arm];
      const int body = trunk.body_sites[arm];
      residual[arm] = Eigen::Map<const Eigen::Vector3d>(d.site_xpos + 3 * body) -
                      Eigen::Map<const Eigen::Vector3d>(d.site_xpos + 3 * tip);
      worst = std::max(worst, residual[arm].norm());
    }
    if (worst < kTolerance_m || it == kMaxIterations) break;
    ++iterations;
    for (std::size_t arm = 0; arm < kArmCount; ++arm) {
      if (residual[arm].norm() < kTolerance_m) continue;
      mj_jacSite(&m, &d, jac.data(), nullptr, layout.pad_sites[arm]);
      Eigen::Matrix3d j3;
      for (std::size_t k = 0; k < kJointsPerArm; ++k) {
        const int dof = layout.joints[arm_joint_index(arm + 1, k + 1)].dof;
        for (int r = 0; r < 3; ++r)
          j3(r, static_cast<Eigen::Index>(k)) = jac[r * nv + dof];
      }
      const Eigen::Matrix3d normal =
          j3.transpose() * j3 + kDamping_m2 * Eigen::Matrix3d::Identity();
      Eigen::Vector3d step = normal.ldlt().solve(j3.transpose() * residual[arm]);
      const double largest = step.cwiseAbs().maxCoeff();
      if (largest > kMaxStep_rad) step *= kMaxStep_rad / largest;
      for (std::size_t k = 0; k < kJointsPerArm; ++k)
        q_deg[static_cast<Eigen::Index>(arm_joint_index(arm + 1, k + 1))] +=
            step[static_cast<Eigen::Index>(k)] * kDegPerRad;
    }
  }
  return worst;
}

}  // namespace

PadKinematicsSolution PadConsistentKinematicMap::solve(const TrunkPosture& posture) const {
  Solver& s = *solver_;
  const std::lock_guard<std::mutex> lock(s.mutex);
  const mjModel& m = *s.model;
  mjData& d = *s.data;

  const auto place = [&](const TrunkPosture& p, const JointVector& q) {
    for (std::size_t k = 1; k <= kColumnJointCount; ++k) {
      const std::size_t j = column_joint_index(k);
      d.qpos[s.layout.joints[j].qpos] = q[static_cast<Eigen::Index>(j)] * kRadPerDeg;
    }
    const std::array<double, 6> hinges = trunk_hinges_deg(p);
    for (std::size_t h = 0; h < kTrunkHingeCount; ++h)
      d.qpos[s.trunk.hinges[h].qpos] = hinges[h] * kRadPerDeg;
  };

  PadKinematicsSolution solution;
  // The first-order arm rows are the guess: deterministic, and within a few tenths of a degree
  // of the solution over the clinical box, so Newton converges in a few steps.
  solution.joints_deg = linear_.joints_deg(posture);
  place(posture, solution.joints_deg);
  solution.max_pad_error_m =
      solve_arms(m, d, s.layout, s.trunk, s.jacobian, solution.joints_deg, solution.iterations);
  if (solution.max_pad_error_m >= kTolerance_m) {
    // Continuation from neutral (Q = 0 there by construction), each step warm-started by the
    // last: still a function of the posture alone.
    JointVector q = JointVector::Zero();
    double error = 0.0;
    for (int k = 1; k <= kContinuationSteps; ++k) {
      const double f = static_cast<double>(k) / kContinuationSteps;
      const TrunkPosture p{f * posture.flexion_deg, f * posture.side_flexion_deg,
                           f * posture.rotation_deg};
      const JointVector column = linear_.joints_deg(p);
      q.tail<kColumnJointCount>() = column.tail<kColumnJointCount>();
      place(p, q);
      error = solve_arms(m, d, s.layout, s.trunk, s.jacobian, q, solution.iterations);
    }
    if (error < solution.max_pad_error_m) {
      solution.joints_deg = q;
      solution.max_pad_error_m = error;
    }
  }
  solution.converged = solution.max_pad_error_m < kTolerance_m;
  return solution;
}

JointVector PadConsistentKinematicMap::joints_deg(const TrunkPosture& posture) const {
  return solve(posture).joints_deg;
}

}  // namespace dorsa::engine
