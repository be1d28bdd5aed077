// The always-on safety supervisor: every tick, before any controller runs, it judges the sensor
// frame against the patient's limits and says whether the therapy may proceed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/pads.hpp"
#include "engine/model/plant.hpp"

namespace dorsa::engine {

/// Thresholds, from models/safety.toml (each value explained there).
struct SafetySettings {
  double max_tracking_error_deg = 5.0;  ///< |measured − reference| on any joint
  double force_hold_fraction = 1.0;     ///< pause the movement above this share of a pad's limit
  double force_resume_fraction = 0.8;   ///< resume once every pad is back below this share
  double force_stop_fraction = 1.5;     ///< stop the therapy above this share
  double max_force_hold_s = 10.0;       ///< a pause for force that lasts longer stops the therapy
  double joint_limit_margin_deg = 1.0;  ///< tolerated reading beyond a mechanical limit
  std::uint32_t max_stale_frames = 5;   ///< consecutive ticks without a new sensor frame
};

enum class SafetyAction : std::uint8_t {
  proceed,  ///< follow the plan
  hold,     ///< pause the plan where it is (time stops), keep controlling
  stop,     ///< safety stop: cut the drive at once; the shorted windings brake the joints
  fault,    ///< the sensors cannot be trusted: cut the drive now
};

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
};

struct SafetyAssessment {
  SafetyAction action = SafetyAction::proceed;
  SafetyReason reason = SafetyReason::none;
  std::size_t index = 0;  ///< the joint or pad concerned
  double value = 0.0;     ///< what was read
  double limit = 0.0;     ///< what it was judged against
  double held_s = 0.0;    ///< force_hold_expired: how long the therapy was held
};

/// Human-readable one-liner for the event log, e.g. "pad 3 (abdomen_left) 61.2 N, limit 60.0 N".
std::string describe(const SafetyAssessment& assessment);
/// The same into a caller's buffer (cut to fit), for the control thread: no allocation.
std::string_view describe(const SafetyAssessment& assessment, std::span<char> buffer);

class SafetySupervisor {
 public:
  SafetySupervisor(const SafetySettings& settings, const JointLimits& joint_limits);

  /// Judges one tick. `force_limit_N` is the current segment's per-pad limit; a pad's force counts
  /// by its magnitude (a strap pulling hard loads the body as much as a pad pressing). A hold
  /// persists (with hysteresis) until the forces fall back; stop and fault are final.
  SafetyAssessment assess(const SensorFrame& frame, const JointVector& reference_deg,
                          const PadForces& force_limit_N, const PlantHealth& health, double dt_s);

  bool holding() const { return holding_; }

 private:
  SafetySettings settings_;
  JointLimits joint_limits_;
  bool holding_ = false;
  double hold_elapsed_s_ = 0.0;
  std::uint32_t last_sequence_ = 0;
  std::uint32_t stale_frames_ = 0;
  bool seen_frame_ = false;
};

}  // namespace dorsa::engine
