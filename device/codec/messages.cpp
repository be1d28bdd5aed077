#include "device/codec/messages.hpp"

#include <cstring>

#include "device/codec/fixed_point.hpp"

namespace dorsa::device {
namespace {

/// Little-endian writer over a frame's payload; the layouts in message_type.hpp fix the sizes.
class Writer {
 public:
  Writer(Frame& f, MessageType type) : f_(f) {
    f_.type = type;
    f_.length = 0;
  }
  void u8(std::uint8_t v) { f_.payload[f_.length++] = v; }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v & 0xFFU));
    u8(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) {
    u16(static_cast<std::uint16_t>(v & 0xFFFFU));
    u16(static_cast<std::uint16_t>(v >> 16));
  }
  void i16(std::int16_t v) { u16(static_cast<std::uint16_t>(v)); }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }

 private:
  Frame& f_;
};

class Reader {
 public:
  explicit Reader(const Frame& f) : f_(f) {}
  std::uint8_t u8() { return f_.payload[at_++]; }
  std::uint16_t u16() {
    const std::uint16_t lo = u8();
    return static_cast<std::uint16_t>(lo | (u8() << 8));
  }
  std::uint32_t u32() {
    const std::uint32_t lo = u16();
    return lo | (static_cast<std::uint32_t>(u16()) << 16);
  }
  std::int16_t i16() { return static_cast<std::int16_t>(u16()); }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }

 private:
  const Frame& f_;
  std::size_t at_ = 0;
};

/// A frame may be read as `type` when it is one and its length is the layout's.
bool readable(const Frame& f, MessageType type) {
  const MessageLayout* layout = message_layout(static_cast<std::uint8_t>(type));
  return f.type == type && layout != nullptr && f.length == layout->payload_bytes;
}

}  // namespace

std::string_view master_state_name(MasterState state) {
  switch (state) {
    case MasterState::idle:
      return "idle";
    case MasterState::configured:
      return "configured";
    case MasterState::running:
      return "running";
    case MasterState::paused:
      return "paused";
    case MasterState::stopping:
      return "stopping";
    case MasterState::stopped:
      return "stopped";
    case MasterState::watchdog_hold:
      return "watchdog_hold";
    case MasterState::emergency:
      return "emergency";
  }
  return "unknown";
}

std::string_view error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::none:
      return "none";
    case ErrorCode::unsupported_version:
      return "unsupported protocol version";
    case ErrorCode::bad_state:
      return "not possible in the master's state";
    case ErrorCode::unknown_controller:
      return "unknown controller variant";
    case ErrorCode::settings_mismatch:
      return "the master's controller settings differ from dorsa's";
    case ErrorCode::bad_configuration:
      return "invalid configuration";
  }
  return "unknown error";
}

bool Configure::set_controller(std::string_view name) {
  if (name.size() > controller.size()) return false;
  controller.fill('\0');
  std::memcpy(controller.data(), name.data(), name.size());
  return true;
}

std::string_view Configure::controller_name() const {
  std::size_t n = 0;
  while (n < controller.size() && controller[n] != '\0')
    ++n;
  return {controller.data(), n};
}

void encode(const Hello& m, Frame& f) {
  Writer w(f, MessageType::hello);
  w.u8(m.version);
  w.u8(m.host_major);
}

void encode(const HelloReply& m, Frame& f) {
  Writer w(f, MessageType::hello_reply);
  w.u8(m.version);
  w.u16(m.firmware);
  w.u16(m.capabilities);
  w.u8(m.joints);
  w.u8(m.pads);
  w.u16(m.period_us);
}

void encode(const Configure& m, Frame& f) {
  Writer w(f, MessageType::configure);
  w.u16(m.period_us);
  w.u16(m.watchdog_ms);
  w.u32(m.settings_hash);
  for (const char c : m.controller)
    w.u8(static_cast<std::uint8_t>(c));
}

void encode(const ConfigureJoint& m, Frame& f) {
  Writer w(f, MessageType::configure_joint);
  bool saturated = false;
  w.u8(m.joint);
  w.i16(to_counts<std::int16_t>(m.min_deg, kLimitLsb_deg, saturated));
  w.i16(to_counts<std::int16_t>(m.max_deg, kLimitLsb_deg, saturated));
  for (const double g : m.gains)
    w.i32(to_counts<std::int32_t>(g, kGainLsb, saturated));
}

void encode(const AttachReport& m, Frame& f) {
  Writer w(f, MessageType::attach_report);
  bool saturated = false;
  for (const double force : m.pad_force_N)
    w.i16(to_counts<std::int16_t>(force, kForceLsb_N, saturated));
  w.u8(m.attached);
}

void encode(const Reference& m, Frame& f) {
  Writer w(f, MessageType::reference);
  bool saturated = false;
  std::array<std::int16_t, 2 * kJointCount> counts{};
  for (std::size_t j = 0; j < kJointCount; ++j) {
    counts[j] = to_counts<std::int16_t>(m.position_deg[static_cast<Eigen::Index>(j)], kAngleLsb_deg,
                                        saturated);
    counts[kJointCount + j] = to_counts<std::int16_t>(
        m.velocity_deg_s[static_cast<Eigen::Index>(j)], kVelocityLsb_deg_s, saturated);
  }
  w.u8(static_cast<std::uint8_t>(m.flags |
                                 (saturated ? static_cast<std::uint8_t>(kReferenceSaturated) : 0)));
  for (const std::int16_t c : counts)
    w.i16(c);
}

void encode(const Telemetry& m, Frame& f) {
  Writer w(f, MessageType::telemetry);
  bool saturated = false;
  w.u32(m.tick);
  w.u8(m.reference_sequence);
  w.u8(static_cast<std::uint8_t>(m.state));
  w.u8(m.faults);
  w.u8(m.flags);
  for (std::size_t j = 0; j < kJointCount; ++j)
    w.i16(to_counts<std::int16_t>(m.angle_deg[static_cast<Eigen::Index>(j)], kAngleLsb_deg,
                                  saturated));
  for (const double force : m.pad_force_N)
    w.i16(to_counts<std::int16_t>(force, kForceLsb_N, saturated));
}

void encode(const Stop& m, Frame& f) {
  Writer w(f, MessageType::stop);
  w.u8(static_cast<std::uint8_t>(m.category));
  w.u8(m.reason);
}

void encode(const Heartbeat& m, Frame& f) {
  Writer w(f, MessageType::heartbeat);
  w.u8(m.host_state);
}

void encode(const Ack& m, Frame& f) {
  Writer w(f, MessageType::ack);
  w.u8(static_cast<std::uint8_t>(m.type));
  w.u8(m.sequence);
  w.u8(static_cast<std::uint8_t>(m.result));
}

void encode(const Error& m, Frame& f) {
  Writer w(f, MessageType::error);
  w.u8(static_cast<std::uint8_t>(m.code));
  w.u8(m.detail);
}

void encode_empty(MessageType type, Frame& f) {
  f.type = type;
  f.length = 0;
}

std::optional<Hello> decode_hello(const Frame& f) {
  if (!readable(f, MessageType::hello)) return std::nullopt;
  Reader r(f);
  Hello m;
  m.version = r.u8();
  m.host_major = r.u8();
  return m;
}

std::optional<HelloReply> decode_hello_reply(const Frame& f) {
  if (!readable(f, MessageType::hello_reply)) return std::nullopt;
  Reader r(f);
  HelloReply m;
  m.version = r.u8();
  m.firmware = r.u16();
  m.capabilities = r.u16();
  m.joints = r.u8();
  m.pads = r.u8();
  m.period_us = r.u16();
  return m;
}

std::optional<Configure> decode_configure(const Frame& f) {
  if (!readable(f, MessageType::configure)) return std::nullopt;
  Reader r(f);
  Configure m;
  m.period_us = r.u16();
  m.watchdog_ms = r.u16();
  m.settings_hash = r.u32();
  for (char& c : m.controller)
    c = static_cast<char>(r.u8());
  return m;
}

std::optional<ConfigureJoint> decode_configure_joint(const Frame& f) {
  if (!readable(f, MessageType::configure_joint)) return std::nullopt;
  Reader r(f);
  ConfigureJoint m;
  m.joint = r.u8();
  if (m.joint >= kJointCount) return std::nullopt;
  m.min_deg = from_counts(r.i16(), kLimitLsb_deg);
  m.max_deg = from_counts(r.i16(), kLimitLsb_deg);
  for (double& g : m.gains)
    g = from_counts(r.i32(), kGainLsb);
  return m;
}

std::optional<AttachReport> decode_attach_report(const Frame& f) {
  if (!readable(f, MessageType::attach_report)) return std::nullopt;
  Reader r(f);
  AttachReport m;
  for (double& force : m.pad_force_N)
    force = from_counts(r.i16(), kForceLsb_N);
  m.attached = r.u8();
  return m;
}

std::optional<Reference> decode_reference(const Frame& f) {
  if (!readable(f, MessageType::reference)) return std::nullopt;
  Reader r(f);
  Reference m;
  m.flags = r.u8();
  for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(kJointCount); ++j)
    m.position_deg[j] = from_counts(r.i16(), kAngleLsb_deg);
  for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(kJointCount); ++j)
    m.velocity_deg_s[j] = from_counts(r.i16(), kVelocityLsb_deg_s);
  return m;
}

std::optional<Telemetry> decode_telemetry(const Frame& f) {
  if (!readable(f, MessageType::telemetry)) return std::nullopt;
  Reader r(f);
  Telemetry m;
  m.tick = r.u32();
  m.reference_sequence = r.u8();
  const std::uint8_t state = r.u8();
  if (state > static_cast<std::uint8_t>(MasterState::emergency)) return std::nullopt;
  m.state = static_cast<MasterState>(state);
  m.faults = r.u8();
  m.flags = r.u8();
  for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(kJointCount); ++j)
    m.angle_deg[j] = from_counts(r.i16(), kAngleLsb_deg);
  for (double& force : m.pad_force_N)
    force = from_counts(r.i16(), kForceLsb_N);
  return m;
}

std::optional<Stop> decode_stop(const Frame& f) {
  if (!readable(f, MessageType::stop)) return std::nullopt;
  Reader r(f);
  const std::uint8_t category = r.u8();
  if (category > static_cast<std::uint8_t>(StopCategory::controlled)) return std::nullopt;
  return Stop{static_cast<StopCategory>(category), r.u8()};
}

std::optional<Heartbeat> decode_heartbeat(const Frame& f) {
  if (!readable(f, MessageType::heartbeat)) return std::nullopt;
  Reader r(f);
  return Heartbeat{r.u8()};
}

std::optional<Ack> decode_ack(const Frame& f) {
  if (!readable(f, MessageType::ack)) return std::nullopt;
  Reader r(f);
  Ack m;
  const std::uint8_t type = r.u8();
  if (message_layout(type) == nullptr) return std::nullopt;
  m.type = static_cast<MessageType>(type);
  m.sequence = r.u8();
  m.result = static_cast<ErrorCode>(r.u8());
  return m;
}

std::optional<Error> decode_error(const Frame& f) {
  if (!readable(f, MessageType::error)) return std::nullopt;
  Reader r(f);
  Error m;
  m.code = static_cast<ErrorCode>(r.u8());
  m.detail = r.u8();
  return m;
}

std::uint32_t settings_hash(std::string_view text) {
  std::uint32_t hash = 2166136261U;
  for (const char c : text) {
    hash ^= static_cast<std::uint8_t>(c);
    hash *= 16777619U;
  }
  return hash;
}

}  // namespace dorsa::device
