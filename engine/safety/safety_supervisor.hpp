// The always-on safety supervisor: every tick, before any controller runs, it judges the sensor
// frame against the patient's limits and the plausibility of the sensors, and says whether the
// therapy may proceed, must hold, or must stop — and in which stop category of IEC 60204-1.
// It knows nothing of the controllers: only the frames, the references and the limits.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/pads.hpp"
#include "engine/model/plant.hpp"

namespace dorsa::engine {

/// Thresholds, from models/safety.toml (each value explained there and in docs/safety.md).
struct SafetySettings {
  double max_tracking_error_deg = 5.0;  ///< |measured − reference| on any joint
  double force_hold_fraction = 1.0;     ///< pause the movement above this share of a pad's limit
  double force_resume_fraction = 0.8;   ///< resume once every pad is back below this share
  double force_stop_fraction = 1.5;     ///< stop the therapy above this share
  double max_force_hold_s = 10.0;       ///< a pause for force that lasts longer stops the therapy
  double joint_limit_margin_deg = 1.0;  ///< tolerated reading beyond a mechanical limit
  std::uint32_t max_stale_frames = 5;   ///< consecutive ticks without a new sensor frame

  double speed_window_s = 0.2;            ///< speeds are measured over this window
  double joint_speed_factor = 1.5;        ///< a joint faster than this × its plan's peak speed …
  double joint_speed_margin_deg_s = 5.0;  ///< … plus this is out of control: protective stop
  double trunk_speed_factor = 1.5;        ///< a trunk axis faster than this × the speed limit
  double jump_factor = 1.5;               ///< a reading moving more than this × a motor's
                                          ///< no-load travel in one tick is implausible
  double stuck_travel_deg = 1.0;          ///< reading frozen while the reference moved this far
  double max_saturation_s = 1.0;          ///< a drive saturated this long without a break
  /// A drive that does not respond: its commanded effort over the speed window (mean duty −
  /// ω/ω_nl, the share of its stall torque the motor model gives at the measured speed) at
  /// least this large …
  double unresponsive_effort = 0.3;
  double unresponsive_error_deg = 0.1;  ///< … while its joint stays this far behind, pushed
  double unresponsive_s = 1.0;          ///< … for this long (a leaky count): protective stop
  double contact_lost_N = 1.0;          ///< a pad's raw reading below this has lost contact
  double contact_lost_s = 0.0;          ///< … for this long (0: the rule is off, docs/safety.md)
  double attach_min_N = 3.0;            ///< before the first movement every pad reads at least
  double attach_max_N = 40.0;           ///< … this much and at most this much
  double protective_stop_s = 0.5;       ///< category 1: decelerate along the path within this
  double protective_hold_s = 0.5;       ///< … hold at rest this long, then remove power
  double restart_ramp_s = 2.0;          ///< a restart moves from the measured posture to the
                                        ///< reference over this long
  /// The start ramp (start_ramp.hpp): a session whose first reading is further than this from
  /// the plan's start on some joint ramps there first …
  double start_ramp_tolerance_deg = 1.0;
  double start_ramp_max_deg = 60.0;          ///< … unless a trunk axis is further than this
  double start_ramp_max_off_map_deg = 10.0;  ///< … or a joint this far off the map: refused
  double start_ramp_speed_share = 0.5;       ///< of what the speed rules allow, at the ramp's peak
};

/// IEC 60204-1 §9.2.2: category 0 removes power at once; category 1 decelerates under power
/// then removes it; category 2 decelerates and keeps power (a pause, a force hold).
enum class StopCategory : std::uint8_t { none, category_0, category_1, category_2 };

std::string_view stop_category_name(StopCategory category);

enum class SafetyAction : std::uint8_t {
  proceed,  ///< follow the plan
  hold,     ///< pause the plan where it is (time stops), keep controlling (category 2)
  stop,     ///< protective stop (category 1): decelerate along the path, hold, remove power
  fault,    ///< control is impossible or unsafe: remove power now (category 0)
};

StopCategory stop_category(SafetyAction action);

enum class SafetyReason : std::uint8_t {
  none,
  pad_force,           ///< a pad's force above its admissible limit (paper §2.3, F⁺_ext)
  force_hold_expired,  ///< a force hold that did not relieve the pads within max_force_hold_s
                       ///< (`limit`: the resume threshold the pad did not fall below)
  tracking_error,      ///< a joint far from its reference: blocked, slipping or colliding
  joint_range,         ///< a joint read beyond its mechanical limit
  stale_sensors,       ///< no new sensor frame for too long
  invalid_reading,     ///< a reading that is not a number
  plant_fault,         ///< the plant or device reported a fault
  joint_speed,         ///< a joint moving much faster than its plan asks
  trunk_speed,         ///< a trunk axis moving faster than the segment's speed limit allows
  sensor_jump,         ///< a potentiometer moved more in one tick than its motor can
  sensor_stuck,        ///< a potentiometer frozen while its joint is driven along the path
  saturation,          ///< a drive saturated for too long: the joint cannot follow
  drive_unresponsive,  ///< a drive commanded hard while its joint does not follow: a dead
                       ///< motor or driver (`value`: the effort, `held_s`: for how long)
  contact_lost,        ///< a pad no longer presses on the body (strap loose or off)
  pad_ceiling,         ///< a pad read above its region's ISO/TS 15066 ceiling
  not_attached,        ///< attach check: a pad's contact force outside the window
  start_too_far,       ///< before the first movement: a trunk axis too far from the plan's start
                       ///< to ramp there (start_ramp.hpp; `value` its distance, `limit` the bound)
  start_off_map,       ///< before the first movement: a joint too far off the posture the column
                       ///< reads (an arm moved by hand, a strap slipped) to ramp it along the map
};

std::string_view safety_reason_name(SafetyReason reason);

struct SafetyAssessment {
  SafetyAction action = SafetyAction::proceed;
  SafetyReason reason = SafetyReason::none;
  std::size_t index = 0;  ///< the joint, pad or trunk axis concerned
  double value = 0.0;     ///< what was read
  double limit = 0.0;     ///< what it was judged against
  double held_s = 0.0;    ///< force_hold_expired: how long the therapy was held
};

/// Human-readable one-liner for the event log, e.g. "pad 3 (abdomen_left) 61.2 N, limit 60.0 N".
std::string describe(const SafetyAssessment& assessment);
/// The same into a caller's buffer (cut to fit), for the control thread: no allocation.
std::string_view describe(const SafetyAssessment& assessment, std::span<char> buffer);

/// What the supervisor knows of the machine, beyond the joints' ranges. Zeros switch a rule off.
struct SupervisedMachine {
  JointLimits range{};
  /// Each joint's no-load speed at full duty (the fastest its motor can turn it), deg/s.
  JointVector max_motor_speed_deg_s = JointVector::Zero();
  /// Trunk posture rate from the column joints' rates (flexion, side flexion, rotation), the
  /// kinematic map's pseudo-inverse at neutral; zero: no trunk speed rule.
  Eigen::Matrix<double, 3, 5> trunk_from_column = Eigen::Matrix<double, 3, 5>::Zero();
};

/// The machine as `map` and the motors' no-load speeds describe it: the trunk's rates from the
/// column's by the least-squares inverse of the map's column rows at neutral (one degree on
/// each axis).
SupervisedMachine supervised_machine(const KinematicMap& map,
                                     const JointVector& max_motor_speed_deg_s);

/// One tick's view for the supervisor.
struct SupervisorInput {
  const SensorFrame& frame;
  const JointVector& reference_deg;
  const PadForces& force_limit_N;
  const PlantHealth& health;
  double dt_s = 0.01;
  double trunk_speed_limit_deg_s = 0.0;  ///< the segment's; 0: not judged
  std::size_t saturated_joints = 0;      ///< the last command's saturated drives
  /// The drive is on and following the references (stuck and saturation are judged only then).
  bool driving = true;
  /// Joint speeds the loop commands beyond the plan's (the force yield's, eq. 4), deg/s; the
  /// joint speed rule allows their size on top of the plan's peak. Null: none.
  const JointVector* beyond_plan_deg_s = nullptr;
  /// The duty cycles commanded in the last tick (what the bridges were given, in [−1, 1]): the
  /// drive-response rule compares them with the motion they produced. Null: not judged.
  const JointVector* commanded_duty = nullptr;
};

class SafetySupervisor {
 public:
  SafetySupervisor(const SafetySettings& settings, const JointLimits& joint_limits);
  SafetySupervisor(const SafetySettings& settings, const SupervisedMachine& machine);

  /// Each joint's peak speed over the plan (deg/s), for the joint speed rule; none set: off.
  void set_planned_joint_speeds(const JointVector& peak_deg_s);

  /// The attach check (§2.1), before the first movement: every pad's raw reading must lie in
  /// [attach_min_N, attach_max_N]. Passing tares the pads: from then on force rules judge the
  /// reading minus this one (the interaction force f_ext; the strapping's own pressure is zero
  /// in f_ext = K_st (φ_s − φ)). Returns not_attached naming the first pad outside.
  SafetyAssessment attach(const SensorFrame& frame);
  /// No attach check (the free orthosis, by an engineer's explicit option): no tare, no
  /// contact-loss rule.
  void attach_without_body();

  /// Judges one tick. A hold persists (with hysteresis) until the forces fall back; stop and
  /// fault are final for this supervisor (a restart starts a new judgement with restart()).
  SafetyAssessment assess(const SupervisorInput& input);
  /// The same with only the classic rules' inputs (tests, tools).
  SafetyAssessment assess(const SensorFrame& frame, const JointVector& reference_deg,
                          const PadForces& force_limit_N, const PlantHealth& health, double dt_s);

  /// The interaction force of each pad along the skin's normal: reading − tare (signed: + the
  /// pad presses). What the nominal model's τ_r = Jᵀ f_ext takes.
  PadForces interaction_force_N(const SensorFrame& frame) const;
  /// The force each pad's patient feels, ‖F_ext‖ of §2.3: the magnitude of normal and shear,
  /// each tared, where the cells read shear (three-axis); else |normal| alone, which under-reads
  /// whatever shear there is (docs/force.md). What the force and ceiling rules limit.
  PadForces interaction_magnitude_N(const SensorFrame& frame) const;
  /// The tared shear channels of three-axis cells along each cell's x and y axes (zero where
  /// the cells read the normal only).
  PadForces interaction_shear_x_N(const SensorFrame& frame) const;
  PadForces interaction_shear_y_N(const SensorFrame& frame) const;

  /// After an operator's restart: timers, speed history and the force hold start afresh.
  void restart();

  bool holding() const { return holding_; }
  const PadForces& tare_N() const { return tare_N_; }
  const SupervisedMachine& machine() const { return machine_; }
  const SafetySettings& settings() const { return settings_; }

 private:
  static constexpr std::size_t kHistory = 32;

  SafetySettings settings_;
  SupervisedMachine machine_;
  JointVector planned_speed_deg_s_ = JointVector::Zero();
  bool speed_rule_ = false;
  PadForces tare_N_{};
  PadForces tare_shear_x_N_{};
  PadForces tare_shear_y_N_{};
  bool contact_rule_ = false;
  bool holding_ = false;
  double hold_elapsed_s_ = 0.0;
  std::uint32_t last_sequence_ = 0;
  std::uint32_t stale_frames_ = 0;
  bool seen_frame_ = false;
  // Readings of the last kHistory new frames (a ring), for speeds and jumps.
  std::array<JointVector, kHistory> history_{};
  std::array<double, kHistory> history_t_s_{};             ///< each reading's own time stamp
  std::array<JointVector, kHistory> history_reference_{};  ///< the reference at each reading
  std::array<JointVector, kHistory> history_beyond_{};     ///< |beyond_plan_deg_s| at each reading
  std::array<JointVector, kHistory> history_duty_{};       ///< the duty that led to each reading
  std::size_t history_count_ = 0;
  std::size_t history_next_ = 0;
  // Stuck: the reading when it last changed, and the reference travel since.
  JointVector frozen_at_deg_ = JointVector::Zero();
  JointVector travel_since_change_deg_ = JointVector::Zero();
  JointVector last_reference_deg_ = JointVector::Zero();
  bool reference_seen_ = false;
  double saturated_s_ = 0.0;
  JointVector unresponsive_s_ = JointVector::Zero();  ///< each drive's leaky count, s
  std::array<double, kPadCount> contact_lost_s_{};
};

}  // namespace dorsa::engine
