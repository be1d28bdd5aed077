// How a session ended: what the control loop returns (engine/), what the manifest records
// (sessions/), and the exit status `dorsa run` gives for it (app/, docs/cli.md).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "dsl/plan/named_enum.hpp"

namespace dorsa {

enum class Outcome : std::uint8_t {
  running,
  completed,
  stopped,
  safety_stop,
  fault,
  failed,
  interrupted,
  link_lost,
  refused,
};

struct OutcomeInfo {
  Outcome value;
  std::string_view name;  ///< the manifest's `outcome`, the report's, the listing's
  int exit_status;        ///< what `dorsa run` returns for it; −1: never a run's end
  bool from_loop;         ///< the control loop can end with it (else only the recorder/reader)
  std::string_view meaning;
};

/// Add a new outcome here (and to the enum): its name in manifests and reports, its exit status
/// (document it in docs/cli.md) and whether the loop may return it follow from this row.
inline constexpr std::array kOutcomes{
    OutcomeInfo{Outcome::running, "running", -1, false,
                "being written, or its writer died and nobody has looked since"},
    OutcomeInfo{Outcome::completed, "completed", 0, true, "the therapy ran to its end"},
    OutcomeInfo{Outcome::stopped, "stopped", 3, true,
                "the operator stopped it (controlled stop or emergency stop)"},
    OutcomeInfo{Outcome::safety_stop, "safety_stop", 4, true,
                "the safety supervisor stopped it (force, range, tracking)"},
    OutcomeInfo{Outcome::fault, "fault", 5, true,
                "a fault of the plant or device (sensor, link, motor) stopped it"},
    OutcomeInfo{Outcome::failed, "failed", 70, false,
                "dorsa itself failed (an error or a bug) before the end"},
    OutcomeInfo{Outcome::interrupted, "interrupted", -1, false,
                "found dead: the process ended without closing the session"},
    OutcomeInfo{Outcome::link_lost, "link_lost", 6, true,
                "the link to the orthosis's master controller fell silent past its watchdog"},
    OutcomeInfo{Outcome::refused, "refused", 7, true,
                "refused to start: the attach check (a pad's contact force outside its window), or "
                "the orthosis too far from the plan's start to ramp there; nothing moved"},
};
static_assert(is_enum_table(kOutcomes), "kOutcomes: one row per Outcome, in order");

constexpr std::string_view outcome_name(Outcome outcome) {
  return name_in(kOutcomes, outcome);
}

constexpr std::optional<Outcome> parse_outcome(std::string_view name) {
  return value_named(kOutcomes, name);
}

/// The exit status of a run that ended so (70, an internal error, for one that cannot).
constexpr int exit_status(Outcome outcome) {
  const auto i = static_cast<std::size_t>(outcome);
  return i < kOutcomes.size() && kOutcomes[i].exit_status >= 0 ? kOutcomes[i].exit_status : 70;
}

/// Exit statuses 0 and 3…: no two outcomes share one, and none takes 1 or 2 (invalid input,
/// usage), which every command uses.
constexpr bool exit_statuses_distinct() {
  for (std::size_t i = 0; i < kOutcomes.size(); ++i) {
    const int s = kOutcomes[i].exit_status;
    if (s == 1 || s == 2) return false;
    for (std::size_t k = 0; k < i; ++k)
      if (s >= 0 && kOutcomes[k].exit_status == s) return false;
  }
  return true;
}
static_assert(exit_statuses_distinct(), "kOutcomes: every exit status its own, none 1 or 2");

}  // namespace dorsa
