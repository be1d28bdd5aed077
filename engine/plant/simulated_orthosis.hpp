// The simulated orthosis: the MuJoCo plant (models/plant.xml, or orthosis.xml alone for the
// body "none") with its 23 geared DC motors, the potentiometers and pad sensors of §3.2, and
// the body of models/bodies/ (a foam dummy or a volunteer), strapped to the six pads by compliant
// connections so that the patient's resistance f_ext = K_st (φ_s − φ) of §2.2 arises at the pads
// by itself. docs/plant.md describes the model as built.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <random>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "dsl/plan/diagnostic.hpp"
#include "dsl/plan/joints.hpp"
#include "dsl/plan/pads.hpp"
#include "engine/model/plant.hpp"
#include "engine/plant/body.hpp"
#include "engine/plant/guarding_schedule.hpp"
#include "engine/plant/joint_motors.hpp"
#include "engine/plant/mujoco_model.hpp"
#include "engine/plant/nominal_orthosis_model.hpp"
#include "engine/plant/orthosis_layout.hpp"
#include "engine/plant/plant_options.hpp"
#include "engine/plant/sensor_chain.hpp"

namespace dorsa::engine {

/// One pad's strap at the last plant step (simulation truth).
struct PadState {
  Eigen::Vector3d stretch_m = Eigen::Vector3d::Zero();  ///< pad point − body point, world frame
  Eigen::Vector3d force_on_body_N = Eigen::Vector3d::Zero();
  /// What the pad's pressure sensor feels: the force along the skin's normal under the pad (the
  /// body point's z axis), + pressing into the body.
  double normal_N = 0.0;
  /// What a three-axis cell also feels: the force in the skin's plane, along the body point's x
  /// and y axes (the pad lies flat on the skin, so its axes are the skin's).
  double shear_x_N = 0.0;
  double shear_y_N = 0.0;
};

/// The trunk's hinges (kTrunkHingeNames order) at the current instant (simulation truth).
struct TrunkState {
  std::array<double, kTrunkHingeCount> angle_deg{};
  std::array<double, kTrunkHingeCount> velocity_deg_s{};
  /// The body's own torque at each hinge: postural control (weight carried, K_st pull, damping)
  /// for a volunteer, the foam's elastic and viscous torque for a dummy.
  std::array<double, kTrunkHingeCount> own_torque_N_m{};
  /// The pads' torque at each hinge: Σ J_bodyᵀ f_pad.
  std::array<double, kTrunkHingeCount> pad_torque_N_m{};
};

class SimulatedOrthosis final : public SimulatedPlant {
 public:
  SimulatedOrthosis(const SimulatedOrthosis&) = delete;
  SimulatedOrthosis& operator=(const SimulatedOrthosis&) = delete;
  ~SimulatedOrthosis() override;

  // Plant: what a controller may use.
  SensorFrame sense() override { return frame_; }
  void actuate(const JointVector& duty) override { duty_ = duty; }
  /// Integrates dt_s in whole plant steps (a fraction of a step is carried to the next call);
  /// the analog filters follow every step, the ADCs sample every sensor period.
  void advance(double dt_s) override;
  PlantHealth health() const override { return health_; }
  std::optional<PlantSampling> sampling() const override {
    return PlantSampling{sensors_.settings().sample_period_s, sensors_.settings().path};
  }

  // SimulatedPlant: what only tests and the truth columns of a recording may read.
  PlantTruth truth() const override;

  /// The motors as the controllers know them (models/motors.toml, not the perturbed ones).
  [[nodiscard]] const JointMotors& motors() const { return nominal_motors_; }
  /// Before a run: moves every orthosis joint offset_deg from where it is, at rest, with the
  /// pads attached where they are (their straps take up the difference) and every sensor
  /// settled on the new state. `dorsa run --initial-error` starts a therapy this way.
  void displace_joints(const JointVector& offset_deg);

  /// The sensors as catalogued (models/sensors.toml): what an estimator may model.
  [[nodiscard]] const SensorSettings& sensor_settings() const { return sensors_.settings(); }
  /// The controllers' nominal model (eq. 11), from models/orthosis.xml.
  [[nodiscard]] NominalOrthosisModel& nominal_model() { return nominal_; }

  [[nodiscard]] const Body& body() const { return body_; }
  [[nodiscard]] double time_s() const { return static_cast<double>(steps_) * step_s_; }
  [[nodiscard]] double step_s() const { return step_s_; }
  [[nodiscard]] const std::array<PadState, kPadCount>& pads() const { return pads_; }
  [[nodiscard]] TrunkState trunk() const;
  /// The resistance multiplier now (1 when not guarding) and the episodes so far.
  [[nodiscard]] double guarding_level() const { return guarding_level_; }
  [[nodiscard]] const std::vector<GuardingEpisode>& guarding_episodes() const {
    return guarding_.episodes();
  }
  [[nodiscard]] const mjModel& model() const { return *model_; }
  [[nodiscard]] const mjData& data() const { return *data_; }
  [[nodiscard]] const OrthosisLayout& layout() const { return layout_; }
  /// How close the explicit forces come to making a step unstable: 1 is the limit; the factory
  /// refuses more than 0.5 (docs/plant.md, "Plant step").
  [[nodiscard]] double stability_index() const { return stability_index_; }

  /// Builds a plant (the factory below is the way in).
  struct Parts;
  explicit SimulatedOrthosis(Parts parts);

 private:
  void step();
  void apply_motors();
  void apply_pads();
  void apply_trunk();
  void track_sensors();
  [[nodiscard]] PadCellForces pad_cells() const;
  /// Faults due by now strike (fault_injection.hpp).
  void strike_faults();
  /// The sensors' frame as the faults have it.
  void fault_frame(SensorFrame& frame);

  MjModelPtr model_;
  MjDataPtr data_;
  OrthosisLayout layout_;
  std::optional<TrunkLayout> trunk_layout_;  ///< empty for "none"
  Body body_;
  JointMotors nominal_motors_;
  JointMotors plant_motors_;
  NominalOrthosisModel nominal_;
  SensorChain sensors_;
  GuardingSchedule guarding_;
  double step_s_;
  std::size_t steps_per_sample_;
  std::uint64_t steps_ = 0;
  double carry_s_ = 0.0;
  JointVector duty_ = JointVector::Zero();
  SensorFrame frame_;
  PlantHealth health_;
  std::array<PadState, kPadCount> pads_{};
  std::array<double, kTrunkHingeCount> own_torque_N_m_{};
  double guarding_level_ = 1.0;
  double stability_index_ = 0.0;
  std::vector<mjtNum> jac_tip_;   ///< 3 × nv scratch
  std::vector<mjtNum> jac_body_;  ///< 3 × nv scratch
  double strap_preload_N_ = 0.0;
  std::vector<InjectedFault> faults_;  ///< not yet struck, by time
  std::array<bool, kJointCount> stuck_{};
  JointVector stuck_at_deg_ = JointVector::Zero();
  std::array<bool, kJointCount> noisy_{};
  std::array<bool, kJointCount> motor_failed_{};
  std::array<bool, kPadCount> pad_off_{};
  std::array<double, 3> spasm_since_s_{-1.0, -1.0, -1.0};
  bool dropout_ = false;
  std::mt19937_64 fault_rng_;
};

/// Makes the simulated orthosis with the body of models_dir/bodies/<body>.toml. Errors:
/// an unknown body (the diagnostic lists the valid ones), or any model or settings file that
/// is missing or wrong (with its file, line and column).
[[nodiscard]] Result<std::unique_ptr<SimulatedOrthosis>> make_simulated_orthosis(
    const std::filesystem::path& models_dir, std::string_view body_name,
    const PlantOptions& options = {});

/// The same with a body already read (tests use bodies of their own).
[[nodiscard]] Result<std::unique_ptr<SimulatedOrthosis>> make_simulated_orthosis(
    const std::filesystem::path& models_dir, const Body& body, const PlantOptions& options = {});

}  // namespace dorsa::engine
