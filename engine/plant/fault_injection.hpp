// Faults the simulator can inject (`dorsa run … --sim --fault KIND@SECONDS[:TARGET]`), each a
// failure a real orthosis can suffer, none announced to the loop: the supervisor must find it
// in the frames. docs/cli.md lists them; docs/safety.md states how fast each is found.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "dsl/plan/diagnostic.hpp"

namespace dorsa::engine {

enum class FaultKind : std::uint8_t {
  sensor_stuck,    ///< JOINT: its potentiometer's reading freezes (a seized wiper, a dead ADC)
  sensor_noise,    ///< JOINT: its reading jumps at random by degrees (a worn, dirty track)
  sensor_dropout,  ///< every frame stops coming (a cable, the bus)
  motor_fail,      ///< JOINT: its motor gives no torque at all (an open winding, a dead driver)
  spasm,           ///< AXIS: the body's muscles add a sudden torque step about that axis
  pad_off,         ///< PAD: the strap comes loose: the pad neither holds nor presses any more
};

inline constexpr std::size_t kFaultKindCount = 6;

std::string_view fault_kind_name(FaultKind kind);

/// What a kind's target names: nothing, a joint (theta11…alpha5), a trunk axis (flexion,
/// side_flexion, rotation) or a pad (shoulder_left…hip_right, or 1…6).
enum class FaultTarget : std::uint8_t { none, joint, axis, pad };
FaultTarget fault_target(FaultKind kind);

struct InjectedFault {
  FaultKind kind = FaultKind::sensor_dropout;
  double at_s = 0.0;       ///< session time at which it strikes
  std::size_t target = 0;  ///< joint, axis or pad index
  std::string text;        ///< as written, for the record
};

/// The body's torque step in a spasm, at each of the two spinal levels (N·m): about twice the
/// torque a volunteer's K_st gives at the therapy's largest angles (docs/plant.md), enough to
/// load the pads beyond their limits within a fraction of a second.
inline constexpr double kSpasmTorque_N_m = 40.0;
/// A spasm reaches its full torque over this long (a muscle's rise time).
inline constexpr double kSpasmRise_s = 0.1;
/// sensor-noise: the RMS of the random jumps, degrees.
inline constexpr double kSensorNoise_deg = 10.0;

/// Parses KIND@SECONDS[:TARGET]; errors say what is wrong and list the valid words.
[[nodiscard]] Result<InjectedFault> parse_fault(std::string_view text);

}  // namespace dorsa::engine
