// The control loop's modes, as the engine sets them and the `mode` column of the telemetry records
// them (docs/sessions.md). Shared by engine/ (which writes them) and sessions/ (which reads them).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "dsl/plan/named_enum.hpp"

namespace dorsa {

/// The recorded code is the enumerator's value: never renumber, only append.
enum class LoopMode : std::int32_t {
  run = 0,
  paused = 1,
  stopping = 2,
  stopped = 3,
  restarting = 4,
  yielding = 5,
  returning = 6,
  starting = 7
};

struct LoopModeInfo {
  LoopMode value;
  std::string_view name;     ///< as reports and exports print it
  std::string_view meaning;  ///< for docs and --help
};

/// Add a new mode here (and to the enum, at its end): its name in reports, exports and the
/// `mode` column's decoding follow from this row.
inline constexpr std::array kLoopModes{
    LoopModeInfo{LoopMode::run, "run", "the therapy advances and is controlled"},
    LoopModeInfo{LoopMode::paused, "paused",
                 "the operator paused, or the supervisor holds on a pad force: references frozen, "
                 "control on"},
    LoopModeInfo{LoopMode::stopping, "stopping", "a stop profile brings the orthosis to rest"},
    LoopModeInfo{LoopMode::stopped, "stopped", "at rest after a stop; nothing moves"},
    LoopModeInfo{LoopMode::restarting, "restarting",
                 "after a stop, ramping from the measured posture back onto the reference"},
    LoopModeInfo{LoopMode::yielding, "yielding",
                 "a pad force near its limit: the reference gives way through eq. 4 and plan "
                 "time slows (docs/force.md)"},
    LoopModeInfo{LoopMode::returning, "returning",
                 "an abandoned movement: the orthosis returns to neutral along a minimum-jerk "
                 "profile"},
    LoopModeInfo{LoopMode::starting, "starting",
                 "before the plan: ramping from the measured posture to the plan's start "
                 "(docs/safety.md)"},
};
static_assert(is_enum_table(kLoopModes), "kLoopModes: one row per LoopMode, in order");

constexpr std::string_view mode_name(LoopMode mode) {
  return name_in(kLoopModes, mode);
}

/// The mode of a recorded code, or nullopt for a code this dorsa does not know.
constexpr std::optional<LoopMode> mode_from_code(std::int32_t code) {
  if (code < 0 || static_cast<std::size_t>(code) >= kLoopModes.size()) return std::nullopt;
  return static_cast<LoopMode>(code);
}

/// Name of a recorded code ("unknown" for a code this dorsa does not know).
constexpr std::string_view mode_name(std::int32_t code) {
  const std::optional<LoopMode> mode = mode_from_code(code);
  return mode ? mode_name(*mode) : std::string_view{"unknown"};
}

}  // namespace dorsa
