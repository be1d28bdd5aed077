// The start ramp. A session may begin with the orthosis away from the plan's start: a master
// keeps its posture between sessions, and one stopped mid-movement rests where it stopped. The
// first reference would then be a step the tracking and speed rules stop on. Instead the loop
// first moves the reference from the MEASURED posture to the plan's first reference, then starts
// the plan clock. Every therapy starts at neutral, so where the loop has the kinematic map the
// ramp is the return to neutral's path (engine/force/return_to_neutral.hpp: minimum-jerk in
// posture space through the map, the pads kept on the body, the measured posture's off-map part
// fading with it); without a map, the restart ramp's joint-space blend (restart_ramp.hpp). This
// file decides whether a ramp is needed, how long it takes, and whether the posture is too far
// to ramp at all (docs/safety.md, "The start ramp").
#pragma once

#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "dsl/plan/joints.hpp"
#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/posture.hpp"
#include "engine/safety/safety_supervisor.hpp"

namespace dorsa::engine {

struct StartRampInput {
  const JointVector& measured_deg;  ///< the first sensor frame's readings
  const JointVector& start_deg;     ///< the plan's first reference
  const JointLimits& range;         ///< the joints' mechanical ranges
  /// Each joint's peak speed over the plan (the supervisor's joint speed rule); zeros: the rule
  /// allows only its margin.
  const JointVector& planned_peak_deg_s;
  /// Trunk rates from the column joints' (SupervisedMachine); zero: no trunk speed bound.
  const Eigen::Matrix<double, 3, 5>& trunk_from_column;
  double trunk_speed_limit_deg_s = 0.0;  ///< the first segment's; 0: none
  /// The trunk posture the column's readings give (trunk_from_column), and the largest joint's
  /// distance from the map at that posture (the off-map part); null: no map, judged on joints.
  const TrunkPosture* measured_posture = nullptr;
  TrunkPosture start_posture;
  double off_map_deg = 0.0;
  std::size_t off_map_joint = 0;
};

enum class StartRampVerdict : std::uint8_t {
  on_start,       ///< every joint within start_ramp_tolerance_deg: the plan starts at once
  ramp,           ///< ramp from the measured posture over duration_s first
  outside_range,  ///< a joint reads outside its mechanical range: refused, nothing moves
  too_far,        ///< a trunk axis more than start_ramp_max_deg away: refused, nothing moves
  off_map,        ///< a joint more than start_ramp_max_off_map_deg off the map: refused
};

struct StartRampDecision {
  StartRampVerdict verdict = StartRampVerdict::on_start;
  std::size_t joint = 0;      ///< the joint furthest from its start (or the one out of range)
  double distance_deg = 0.0;  ///< its distance from the start (or its reading, out of range)
  /// With a posture: the trunk axis furthest from the start posture, and by how far.
  std::size_t axis = 0;
  double posture_distance_deg = 0.0;
  double duration_s = 0.0;  ///< ramp: how long it takes
  /// ramp: the speed rule that sets the duration (a joint, or a trunk axis when `trunk`); none
  /// when `at_minimum` (restart_ramp_s is the longer).
  std::size_t limiting = 0;
  bool trunk = false;
  bool at_minimum = true;
};

/// Refused: a joint outside its range (beyond the supervisor's margin); with a posture, an axis
/// further than start_ramp_max_deg from the start posture, or a joint further than
/// start_ramp_max_off_map_deg off the map (without a map only the ranges bound the ramp).
/// The minimum-jerk blend's peak speed is 1.875·Δ/d. Each joint's is kept to
/// start_ramp_speed_share of what the supervisor's joint speed rule allows it
/// (joint_speed_factor·peak + joint_speed_margin_deg_s), each trunk axis's to that share of the
/// trunk speed rule (trunk_speed_factor·limit), so that the ramp's motion, its tracking lag and
/// the sensors' noise never trip them; never shorter than restart_ramp_s.
[[nodiscard]] StartRampDecision decide_start_ramp(const StartRampInput& input,
                                                  const SafetySettings& settings);

}  // namespace dorsa::engine
