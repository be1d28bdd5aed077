// The kinds of the session's event log (`events.jsonl`, docs/sessions.md): what the control loop
// reports (engine/), what the recorder and the reader add (sessions/), and what reports count.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "dsl/plan/named_enum.hpp"

namespace dorsa {

enum class EventKind : std::uint8_t {
  start,
  segment,
  pause,
  resume,
  force_hold,
  force_release,
  stop,
  emergency_stop,
  safety_stop,
  fault,
  overrun,
  complete,
  records_dropped,
  session_end,
  interrupted,
  link_lost,
  power_off,
  restart,
  restart_refused,
  attach,
  attach_refused,
  stiffness_identified,
  force_yield,
  force_yield_end,
  movement_abandoned,
  returned_to_neutral,
  hangup,
  start_ramp,
  start_refused,
};

struct EventKindInfo {
  EventKind value;
  std::string_view name;  ///< the `kind` of the log line
  /// The cause of an early end: a report's `end_reason` is the first event of such a kind.
  bool ends_therapy;
  std::string_view meaning;
};

/// Add a new event kind here (and to the enum): its name in the log, its count in every report
/// (`event_counts`) and whether it can be a report's `end_reason` follow from this row.
inline constexpr std::array kEventKinds{
    EventKindInfo{EventKind::start, "start", false, "the therapy starts"},
    EventKindInfo{EventKind::segment, "segment", false, "a plan segment starts"},
    EventKindInfo{EventKind::pause, "pause", false, "the operator paused"},
    EventKindInfo{EventKind::resume, "resume", false, "the operator resumed"},
    EventKindInfo{EventKind::force_hold, "force_hold", false,
                  "a pad force above its limit holds the movement"},
    EventKindInfo{EventKind::force_release, "force_release", false,
                  "the pad forces are back within limits"},
    EventKindInfo{EventKind::stop, "stop", true, "a controlled stop, or the drive cut after it"},
    EventKindInfo{EventKind::emergency_stop, "emergency_stop", true, "the emergency stop"},
    EventKindInfo{EventKind::safety_stop, "safety_stop", true, "the supervisor stopped it"},
    EventKindInfo{EventKind::fault, "fault", true, "a sensor, link or plant fault"},
    EventKindInfo{EventKind::overrun, "overrun", false, "a tick missed its deadline"},
    EventKindInfo{EventKind::complete, "complete", false, "the plan ran to its end"},
    EventKindInfo{EventKind::records_dropped, "records_dropped", false,
                  "the recorder fell behind and dropped telemetry records"},
    EventKindInfo{EventKind::session_end, "session_end", false, "the recorder closed the session"},
    EventKindInfo{EventKind::interrupted, "interrupted", false,
                  "a reader found the session's writer dead"},
    EventKindInfo{EventKind::link_lost, "link_lost", true,
                  "the link to the master controller was lost (a fault of its own kind)"},
    EventKindInfo{EventKind::power_off, "power_off", false,
                  "the drives are cut (after a stop, a fault or the end)"},
    EventKindInfo{EventKind::restart, "restart", false,
                  "the operator restarted motion after a stop, from the measured posture"},
    EventKindInfo{EventKind::restart_refused, "restart_refused", false,
                  "a restart asked for while the stop's cause persists"},
    EventKindInfo{EventKind::attach, "attach", false,
                  "the attach check before the first movement, passed or skipped by an engineer"},
    EventKindInfo{EventKind::attach_refused, "attach_refused", true,
                  "the attach check failed: the therapy does not start"},
    // Its details are the report's `identified_stiffness` (the last one counts): logged when an
    // axis is first identified, every 30 s after, and when the drive is cut.
    EventKindInfo{EventKind::stiffness_identified, "stiffness_identified", false,
                  "the patient's trunk stiffness per axis as identified so far (eq. 5)"},
    EventKindInfo{EventKind::force_yield, "force_yield", false,
                  "a pad force passed the yield threshold: the reference gives way (eq. 4)"},
    EventKindInfo{EventKind::force_yield_end, "force_yield_end", false,
                  "the forces are back under the yield threshold and the reference on the plan"},
    EventKindInfo{EventKind::movement_abandoned, "movement_abandoned", false,
                  "held at the force limit too long: the movement is not completed and the "
                  "orthosis returns to neutral"},
    EventKindInfo{EventKind::returned_to_neutral, "returned_to_neutral", false,
                  "back at neutral after an abandoned movement; the plan goes on or ends"},
    // Logged by the console (app/console/) when the operator's terminal closes mid-therapy; the
    // loop's own `stop` for it comes first in the log.
    EventKindInfo{EventKind::hangup, "hangup", true,
                  "the console's terminal closed during the therapy (SIGHUP): a protective stop"},
    EventKindInfo{EventKind::start_ramp, "start_ramp", false,
                  "the orthosis was off the plan's start: the reference ramps from the measured "
                  "posture to the start before the plan clock runs"},
    EventKindInfo{EventKind::start_refused, "start_refused", true,
                  "the orthosis was too far from the plan's start (or outside a joint's range) to "
                  "ramp there: the therapy does not start"},
};
static_assert(is_enum_table(kEventKinds), "kEventKinds: one row per EventKind, in order");

constexpr std::string_view event_name(EventKind kind) {
  return name_in(kEventKinds, kind);
}

constexpr std::optional<EventKind> parse_event_kind(std::string_view name) {
  return value_named(kEventKinds, name);
}

/// True for a kind that explains why a therapy ended early (stop, emergency stop, safety, fault).
constexpr bool ends_therapy(std::string_view name) {
  for (const EventKindInfo& k : kEventKinds)
    if (k.name == name) return k.ends_therapy;
  return false;
}

}  // namespace dorsa
