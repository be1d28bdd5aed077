// The protocol's message types (docs/protocol.md): each has a fixed payload size and a CRC seed.
// The seed is folded into every frame's CRC à la MAVLink v2's CRC_EXTRA: it is derived from the
// message's layout, so two sides that disagree on a layout reject each other's frames as corrupt
// instead of misreading them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

#include "device/codec/crc16.hpp"

namespace dorsa::device {

/// The protocol version this code speaks (HELLO); a master speaking another is refused.
inline constexpr std::uint8_t kProtocolVersion = 1;

enum class MessageType : std::uint8_t {
  hello = 0x01,            ///< host → master: the host's protocol version
  hello_reply = 0x02,      ///< master → host: its version, firmware and capabilities
  configure = 0x03,        ///< host → master: T, watchdog, controller variant (acknowledged)
  configure_joint = 0x04,  ///< host → master: one joint's limits and gains (acknowledged)
  attach_check = 0x05,     ///< host → master: report the pads
  attach_report = 0x06,    ///< master → host: the six pad pressures, which pads are attached
  start = 0x07,            ///< host → master: follow the reference stream (acknowledged)
  reference = 0x08,        ///< host → master, every tick: 23 positions and velocities
  telemetry = 0x09,        ///< master → host, every tick: 23 angles, 6 forces, status
  pause = 0x0A,            ///< host → master (acknowledged)
  resume = 0x0B,           ///< host → master (acknowledged)
  stop = 0x0C,             ///< host → master: category 0 or 1 (acknowledged, repeated)
  heartbeat = 0x0D,        ///< host → master when no reference flows
  ack = 0x0E,              ///< master → host: a command was taken (or refused, with a code)
  error = 0x0F,            ///< master → host: something it cannot do, with a code
};

struct MessageLayout {
  MessageType type;
  std::string_view name;
  std::uint8_t payload_bytes;
  std::string_view fields;  ///< the layout the seed is derived from
};

// clang-format off
inline constexpr std::array<MessageLayout, 15> kMessageLayouts{{
  {MessageType::hello,           "hello",           2, "u8 version,u8 host_major"},
  {MessageType::hello_reply,     "hello_reply",     9, "u8 version,u16 firmware,u16 capabilities,u8 joints,u8 pads,u16 period_us"},
  {MessageType::configure,       "configure",      32, "u16 period_us,u16 watchdog_ms,u32 settings_hash,char[24] controller"},
  {MessageType::configure_joint, "configure_joint",37, "u8 joint,i16 min_cdeg,i16 max_cdeg,i32[8] gains_micro"},
  {MessageType::attach_check,    "attach_check",    0, ""},
  {MessageType::attach_report,   "attach_report",  13, "i16[6] pad_cN,u8 attached"},
  {MessageType::start,           "start",           0, ""},
  {MessageType::reference,       "reference",      93, "u8 flags,i16[23] position_5mdeg,i16[23] velocity_2mdeg_s"},
  {MessageType::telemetry,       "telemetry",      66, "u32 tick,u8 reference_seq,u8 state,u8 faults,u8 flags,i16[23] angle_5mdeg,i16[6] pad_cN"},
  {MessageType::pause,           "pause",           0, ""},
  {MessageType::resume,          "resume",          0, ""},
  {MessageType::stop,            "stop",            2, "u8 category,u8 reason"},
  {MessageType::heartbeat,       "heartbeat",       1, "u8 host_state"},
  {MessageType::ack,             "ack",             3, "u8 type,u8 seq,u8 result"},
  {MessageType::error,           "error",           2, "u8 code,u8 detail"},
}};
// clang-format on

/// The layout of a type byte, or nothing for a type this version does not know.
constexpr const MessageLayout* message_layout(std::uint8_t type) {
  for (const MessageLayout& layout : kMessageLayouts)
    if (static_cast<std::uint8_t>(layout.type) == type) return &layout;
  return nullptr;
}

/// The seed: CRC-16 of name and fields, folded to one byte (MAVLink's CRC_EXTRA recipe).
constexpr std::uint8_t message_seed(const MessageLayout& layout) {
  std::uint16_t crc = kCrc16Initial;
  for (const char c : layout.name)
    crc = crc16_update(crc, static_cast<std::uint8_t>(c));
  crc = crc16_update(crc, static_cast<std::uint8_t>(' '));
  for (const char c : layout.fields)
    crc = crc16_update(crc, static_cast<std::uint8_t>(c));
  return static_cast<std::uint8_t>((crc & 0xFFU) ^ (crc >> 8));
}

constexpr std::string_view message_name(MessageType type) {
  const MessageLayout* layout = message_layout(static_cast<std::uint8_t>(type));
  return layout ? layout->name : "?";
}

}  // namespace dorsa::device
