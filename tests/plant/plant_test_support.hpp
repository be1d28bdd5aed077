// Helpers for the plant's tests: where models/ is, and a stiff PD on the plant's truth (run at
// the plant step, with the nominal model's bias as feedforward) that drives the joints along a
// reference as exactly as the motors allow. Tests only: a controller never reads the truth.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "dsl/plan/joints.hpp"
#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/pads.hpp"
#include "dsl/plan/posture.hpp"
#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "engine/plant/simulated_orthosis.hpp"
#include "engine/trajectory/joint_path_table.hpp"
#include "engine/trajectory/segment_phase.hpp"

namespace dorsa::engine::plant_testing {

inline std::filesystem::path models_dir() {
  if (const char* env = std::getenv("DORSA_MODELS")) return env;
  return std::filesystem::path{DORSA_SOURCE_DIR} / "models";
}

inline std::unique_ptr<SimulatedOrthosis> make_plant(const std::string& profile,
                                                     const PlantOptions& options) {
  auto plant = make_simulated_orthosis(models_dir(), profile, options);
  EXPECT_TRUE(plant.ok());
  for (const Diagnostic& d : plant.diagnostics)
    ADD_FAILURE() << d.path << ": " << d.message;
  return plant.ok() ? std::move(*plant.value) : nullptr;
}

inline std::unique_ptr<SimulatedOrthosis> make_plant(const Body& profile,
                                                     const PlantOptions& options) {
  auto plant = make_simulated_orthosis(models_dir(), profile, options);
  EXPECT_TRUE(plant.ok());
  for (const Diagnostic& d : plant.diagnostics)
    ADD_FAILURE() << d.path << ": " << d.message;
  return plant.ok() ? std::move(*plant.value) : nullptr;
}

inline Body named_body(const std::string& name) {
  auto profile = load_named_body(models_dir(), name);
  EXPECT_TRUE(profile.ok());
  return profile.ok() ? *profile.value : Body{};
}

/// The map the plant tests follow, loaded once per test binary (it solves the arms' inverse
/// kinematics on the MuJoCo model at load).
inline const PadConsistentKinematicMap& pad_map() {
  static const PadConsistentKinematicMap map = [] {
    auto m = PadConsistentKinematicMap::load(models_dir());
    if (!m.ok()) throw std::runtime_error(m.diagnostics.front().message);
    return std::move(*m.value);
  }();
  return map;
}

/// Options for tests that need exact, repeatable dynamics.
inline PlantOptions exact_options() {
  PlantOptions options = PlantOptions::unperturbed();
  options.sensor_noise = false;
  options.guarding = false;
  return options;
}

/// Worst pad force (truth magnitude) and strap stretch seen while running.
struct PadExtremes {
  double force_N = 0.0;
  double stretch_m = 0.0;
  void observe(const SimulatedOrthosis& plant) {
    for (const PadState& pad : plant.pads()) {
      force_N = std::max(force_N, pad.force_on_body_N.norm());
      stretch_m = std::max(stretch_m, pad.stretch_m.norm());
    }
  }
};

/// τ = bias(q, q̇) + Kp (q* − q) + Kd (q̇* − q̇), through each motor's duty (clamped by the plant),
/// updated every `period_s`: the plant step by default (stiff), or the control period T = 0.01 s
/// like the real loop (softer gains, for the discrete loop's stability).
class TruthPd {
 public:
  explicit TruthPd(SimulatedOrthosis& plant, double period_s = 0.0)
      : plant_(plant), period_s_(period_s > 0.0 ? period_s : plant.step_s()) {
    const double stiff = period_s_ <= 0.0015 ? 1.0 : 0.2;
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const auto i = static_cast<Eigen::Index>(j);
      kp_[i] = stiff * (is_column_joint(j) ? 3000.0 : 300.0);  // N·m/rad
      kd_[i] = stiff * (is_column_joint(j) ? 40.0 : 4.0);      // N·m·s/rad, besides the back-EMF
    }
  }

  [[nodiscard]] double period_s() const { return period_s_; }

  /// One period towards q*, q̇* (degrees).
  void step(const JointVector& reference_deg, const JointVector& reference_velocity_deg_s) {
    constexpr double rad = std::numbers::pi / 180.0;
    const PlantTruth truth = plant_.truth();
    const NominalTerms terms =
        plant_.nominal_model().evaluate(truth.angle_deg, truth.velocity_deg_s, PadForces{});
    JointVector duty;
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const auto i = static_cast<Eigen::Index>(j);
      const double torque = terms.bias_N_m[i] +
                            kp_[i] * (reference_deg[i] - truth.angle_deg[i]) * rad +
                            kd_[i] * (reference_velocity_deg_s[i] - truth.velocity_deg_s[i]) * rad;
      duty[i] = plant_.motors()[j].duty_for_torque(torque, truth.velocity_deg_s[i] * rad);
    }
    plant_.actuate(duty);
    plant_.advance(period_s_);
  }

  /// Holds q* for `seconds`.
  void hold(const JointVector& reference_deg, double seconds, PadExtremes* extremes = nullptr) {
    const auto steps = static_cast<int>(std::lround(seconds / period_s_));
    for (int k = 0; k < steps; ++k) {
      step(reference_deg, JointVector::Zero());
      if (extremes) extremes->observe(plant_);
    }
  }

 private:
  SimulatedOrthosis& plant_;
  double period_s_;
  JointVector kp_;
  JointVector kd_;
};

/// Drives the joints along Q(from → to) with the project's sigmoid phase over `duration_s`, the
/// way the references do (engine/trajectory: the path tabulated over the phase, q̇* = θ'(p)·ṗ).
inline void follow(TruthPd& pd, const SimulatedOrthosis& plant, const KinematicMap& map,
                   const TrunkPosture& from, const TrunkPosture& to, double duration_s,
                   PadExtremes* extremes = nullptr) {
  const SegmentPhase phase(duration_s);
  const JointPathTable path(map, from, to);
  JointPathPoint point;
  const auto steps = static_cast<int>(std::lround(duration_s / pd.period_s()));
  for (int k = 1; k <= steps; ++k) {
    const PhaseState s = phase.at(k * pd.period_s());
    path.evaluate(s.p, point);
    pd.step(point.theta_deg, point.dtheta_dp_deg * s.dp_dt_per_s);
    if (extremes) extremes->observe(plant);
  }
}

}  // namespace dorsa::engine::plant_testing
