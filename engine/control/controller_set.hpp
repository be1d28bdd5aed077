// The 23 joint controllers of one variant, stepped together every T: the controller half of the
// loop's tick (§2.3: decentralized, one eq. 11 per joint). The set is immutable once made (like
// MuJoCo's mjModel) and shareable; what changes from tick to tick is a ControllerState (mjData).
#pragma once

#include <array>
#include <cstddef>
#include <string>

#include "dsl/plan/diagnostic.hpp"
#include "dsl/plan/joints.hpp"
#include "engine/control/controller_settings.hpp"
#include "engine/control/joint_controller.hpp"
#include "engine/model/dc_motor.hpp"
#include "engine/model/nominal_terms.hpp"

namespace dorsa::engine {

/// One tick's inputs for all joints. Views of the loop's buffers: nothing is copied.
struct ControlInput {
  const JointVector& reference_deg;
  const JointVector& reference_velocity_deg_s;
  const JointVector& reference_acceleration_deg_s2;
  const JointVector& measured_deg;  ///< SensorFrame::angle_deg
  const NominalTerms& nominal;      ///< at the measured posture and the estimated speed
};

/// One tick's outputs: the duties for Plant::actuate and, for telemetry, the estimates.
struct ControlOutput {
  JointVector duty = JointVector::Zero();              ///< in [−1, 1]
  JointVector error_deg = JointVector::Zero();         ///< δ_a = measured − reference
  JointVector error_rate_deg_s = JointVector::Zero();  ///< δ̂_b
  JointVector velocity_deg_s = JointVector::Zero();    ///< estimated joint speed ẋ* + δ̂_b
  JointVector integral_duty = JointVector::Zero();     ///< the integral's learned load
  std::array<bool, kJointCount> saturated{};           ///< the supply limited the command
  std::size_t saturated_count = 0;
  /// Σ over the joints of each term's |duty|, kControlTerms order: the share each part of the
  /// law carries (docs/control.md, "Term shares").
  PerControlTerm abs_term_duty{};
};

/// Every joint's memory. A default-made state is a reset one: the first step() starts the
/// estimates from its measurements.
struct ControllerState {
  std::array<JointControlState, kJointCount> joints{};
};

class ControllerSet {
 public:
  using Motors = std::array<DcMotor, kJointCount>;
  using Sensors = std::array<SensorChannel, kJointCount>;

  /// The variant for these motors at sample time T. Errors (no line: they are not about the
  /// settings file) for a motor the gain scaling cannot use (K_t, K_e, R, gear, supply must be
  /// positive) and for T ≤ 0 or a derivative filter above the Nyquist frequency 1/(2T).
  /// `sensors` is the measurement chain as catalogued (models/sensors.toml), for the estimator
  /// that models it; the default is an ideal sensor.
  [[nodiscard]] static Result<ControllerSet> create(ControllerSettings settings,
                                                    const Motors& motors, double sample_s,
                                                    const Sensors& sensors = {});

  /// Back to the starting state: the next step() takes its measurement as the estimates' start.
  static void reset(ControllerState& state) { state = ControllerState{}; }

  /// One tick for all joints: no allocation, no I/O.
  void step(ControllerState& state, const ControlInput& input, ControlOutput& output) const;

  [[nodiscard]] const std::string& name() const { return settings_.name; }
  [[nodiscard]] const ControllerSettings& settings() const { return settings_; }
  [[nodiscard]] double sample_s() const { return sample_s_; }
  [[nodiscard]] const JointController& joint(std::size_t index) const { return joints_[index]; }

 private:
  ControllerSet(ControllerSettings settings, std::array<JointController, kJointCount> joints,
                double sample_s)
      : settings_(std::move(settings)), joints_(std::move(joints)), sample_s_(sample_s) {}

  ControllerSettings settings_;
  std::array<JointController, kJointCount> joints_;
  double sample_s_;
};

}  // namespace dorsa::engine
