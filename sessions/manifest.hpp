// The manifest of a session (`manifest.json`): what ran, on whom (by id only: privacy), with
// which controller and settings, when, and how it ended. Written when the session starts
// (outcome `running`) and replaced atomically when it ends or is found interrupted.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "dsl/plan/outcome.hpp"

namespace dorsa::sessions {

inline constexpr std::string_view kManifestFormat = "dorsa-session";
inline constexpr int kManifestFormatVersion = 1;

/// How a session ended: dsl/plan/outcome.hpp, shared with engine/loop and app's exit statuses.
using dorsa::Outcome;

/// What the caller knows when a session starts.
struct SessionInfo {
  std::string software_version;  ///< e.g. "0.1.0"
  std::string therapy;           ///< the plan's name
  std::string script_path;       ///< as given; its file stem names the session folder
  std::string script_text;       ///< kept whole, with its SHA-256, so the run can be replayed
  std::string patient_id;        ///< the profile's id; empty: "anonymous". Never the name.
  std::string plant;             ///< "sim" or "device"
  std::string plant_model;       ///< dummy or patient model, e.g. "medium", "volunteer1"
  std::string controller;        ///< e.g. "twisting-implicit"
  nlohmann::json controller_settings = nlohmann::json::object();  ///< gains etc., as used
  std::optional<std::uint64_t> seed;
  double control_period_s = 0.01;
};

/// Counters kept while the session runs.
struct SessionCounts {
  std::uint64_t ticks = 0;            ///< records pushed by the loop (written + dropped)
  std::uint64_t written_records = 0;  ///< frames handed to the kernel
  std::uint64_t dropped_records = 0;  ///< the ring was full: the record was dropped
  std::uint64_t overruns = 0;         ///< ticks that missed their deadline (real-time pace)
  std::uint64_t events = 0;
  std::uint64_t dropped_events = 0;
};

/// The manifest of a session that has just started.
nlohmann::json initial_manifest(const SessionInfo& info, std::string_view patient_folder,
                                std::chrono::system_clock::time_point start,
                                const nlohmann::json& telemetry);

/// Fills the end of a manifest: outcome, end time, counts and the caller's summary.
void finish_manifest(nlohmann::json& manifest, Outcome outcome,
                     std::chrono::system_clock::time_point end, const SessionCounts& counts,
                     const nlohmann::json& summary);

/// Checks what every reader relies on; the error says which field is missing or wrong.
std::optional<std::string> validate_manifest(const nlohmann::json& manifest);

}  // namespace dorsa::sessions
