// The messages' payloads as typed values, and their conversion to and from frames (fixed point,
// little-endian). Decoding checks the type and the length; a frame of the wrong type gives
// nothing. docs/protocol.md lists every field.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "device/codec/frame_codec.hpp"
#include "dsl/plan/joints.hpp"
#include "dsl/plan/pads.hpp"

namespace dorsa::device {

/// What the master can do (hello_reply.capabilities).
enum Capability : std::uint16_t {
  kCapabilityControllers = 1U << 0,  ///< runs the 23 joint controllers itself (§3.2)
  kCapabilityPadSensors = 1U << 1,   ///< reads the six pad pressure sensors
  kCapabilityWatchdog = 1U << 2,     ///< stops on its own when the link falls silent
  kCapabilityStop1 = 1U << 3,        ///< category 1 stop (controlled, then drive cut)
};

/// The master's state (telemetry.state).
enum class MasterState : std::uint8_t {
  idle = 0,           ///< greeted, not configured
  configured = 1,     ///< configured, holding still, waiting for start
  running = 2,        ///< following the reference stream
  paused = 3,         ///< following, the host has paused the plan
  stopping = 4,       ///< category 1 stop: braking to rest
  stopped = 5,        ///< drive cut after a stop or the end
  watchdog_hold = 6,  ///< the link fell silent: brought to rest, holding, waiting for the operator
  emergency = 7,      ///< category 0 stop: drive cut at once
};
std::string_view master_state_name(MasterState state);

enum MasterFault : std::uint8_t {
  kFaultWatchdog = 1U << 0,  ///< no reference or heartbeat within the watchdog
  kFaultSensor = 1U << 1,
  kFaultMotor = 1U << 2,
};

enum class StopCategory : std::uint8_t {
  cut = 0,         ///< IEC 60204-1 category 0: power removed at once (emergency stop)
  controlled = 1,  ///< category 1: brought to rest under control, then power removed
};

enum class ErrorCode : std::uint8_t {
  none = 0,
  unsupported_version = 1,
  bad_state = 2,  ///< a command the master cannot take in its state
  unknown_controller = 3,
  settings_mismatch = 4,  ///< the master's copy of the variant differs from the host's
  bad_configuration = 5,
};
std::string_view error_code_name(ErrorCode code);

struct Hello {
  std::uint8_t version = kProtocolVersion;
  std::uint8_t host_major = 0;
};
struct HelloReply {
  std::uint8_t version = kProtocolVersion;
  std::uint16_t firmware = 0;
  std::uint16_t capabilities = 0;
  std::uint8_t joints = kJointCount;
  std::uint8_t pads = kPadCount;
  std::uint16_t period_us = 10'000;
};
inline constexpr std::size_t kControllerNameBytes = 24;
struct Configure {
  std::uint16_t period_us = 10'000;
  std::uint16_t watchdog_ms = 250;
  std::uint32_t settings_hash = 0;
  std::array<char, kControllerNameBytes> controller{};  ///< the variant's name, zero-padded

  /// Sets the name; false when it does not fit.
  bool set_controller(std::string_view name);
  std::string_view controller_name() const;
};
inline constexpr std::size_t kGainCount = 8;
struct ConfigureJoint {
  std::uint8_t joint = 0;
  double min_deg = 0.0;
  double max_deg = 0.0;
  /// r1_duty, r2_duty, kp_per_s, kd, ki_per_s2, integral_limit_duty, lipschitz_duty,
  /// derivative_cutoff_Hz (engine/control/joint_controller.hpp)
  std::array<double, kGainCount> gains{};
};
struct AttachReport {
  PadForces pad_force_N{};
  std::uint8_t attached = 0;  ///< bit i: pad i touches the body
};
enum ReferenceFlag : std::uint8_t {
  kReferenceHold = 1U << 0,       ///< inside a hold segment
  kReferenceSaturated = 1U << 1,  ///< a value did not fit its field and was clamped
};
struct Reference {
  std::uint8_t flags = 0;
  JointVector position_deg = JointVector::Zero();
  JointVector velocity_deg_s = JointVector::Zero();
};
enum TelemetryFlag : std::uint8_t {
  kTelemetryExtrapolated = 1U << 0,  ///< no new reference this tick: the last one was carried on
  kTelemetrySaturated = 1U << 1,     ///< some motor's supply saturated
};
struct Telemetry {
  std::uint32_t tick = 0;
  std::uint8_t reference_sequence = 0;  ///< the reference frame these angles were controlled to
  MasterState state = MasterState::idle;
  std::uint8_t faults = 0;
  std::uint8_t flags = 0;
  JointVector angle_deg = JointVector::Zero();
  PadForces pad_force_N{};
};
struct Stop {
  StopCategory category = StopCategory::cut;
  std::uint8_t reason = 0;
};
struct Heartbeat {
  std::uint8_t host_state = 0;
};
struct Ack {
  MessageType type = MessageType::ack;
  std::uint8_t sequence = 0;
  ErrorCode result = ErrorCode::none;
};
struct Error {
  ErrorCode code = ErrorCode::none;
  std::uint8_t detail = 0;
};

// Encoders fill a frame's type, length and payload (the sequence is the link's business).
void encode(const Hello& m, Frame& f);
void encode(const HelloReply& m, Frame& f);
void encode(const Configure& m, Frame& f);
void encode(const ConfigureJoint& m, Frame& f);
void encode(const AttachReport& m, Frame& f);
void encode(const Reference& m, Frame& f);
void encode(const Telemetry& m, Frame& f);
void encode(const Stop& m, Frame& f);
void encode(const Heartbeat& m, Frame& f);
void encode(const Ack& m, Frame& f);
void encode(const Error& m, Frame& f);
/// Messages without a payload: attach_check, start, pause, resume.
void encode_empty(MessageType type, Frame& f);

std::optional<Hello> decode_hello(const Frame& f);
std::optional<HelloReply> decode_hello_reply(const Frame& f);
std::optional<Configure> decode_configure(const Frame& f);
std::optional<ConfigureJoint> decode_configure_joint(const Frame& f);
std::optional<AttachReport> decode_attach_report(const Frame& f);
std::optional<Reference> decode_reference(const Frame& f);
std::optional<Telemetry> decode_telemetry(const Frame& f);
std::optional<Stop> decode_stop(const Frame& f);
std::optional<Heartbeat> decode_heartbeat(const Frame& f);
std::optional<Ack> decode_ack(const Frame& f);
std::optional<Error> decode_error(const Frame& f);

/// FNV-1a of a controller settings text: the configure message's settings_hash.
std::uint32_t settings_hash(std::string_view text);

}  // namespace dorsa::device
