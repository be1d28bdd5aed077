// The manifest of a session (`manifest.json`): what ran, on whom (by id only: privacy), with
// which controller and settings, when, and how it ended. Written when the session starts
// (outcome `running`) and replaced atomically when it ends or is found interrupted.
//
// `Manifest` is the one typed form; to_json / parse_manifest are its one (de)serializer, so no
// reader looks a field up by string. What stays JSON is open by design: the controller's
// settings (each controller has its own), the loop's summary, the figures (report keys) and
// whatever a newer dorsa of the same format version added (kept and written back untouched).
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
/// Raise it when a field changes meaning or a reader would misread an old one; a reader refuses
/// a manifest of a newer version with a clear error instead of guessing.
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

/// The telemetry file beside the manifest, as the recorder wrote it.
struct ManifestTelemetry {
  std::string file;    ///< relative to the session folder
  std::string format;  ///< "dorsa-telemetry"
  int format_version = 0;
  std::uint64_t columns = 0;
  std::uint64_t record_bytes = 0;
  std::uint64_t frame_bytes = 0;
  std::optional<std::string> compression;     ///< "zstd" or "none"; absent in early sessions
  std::optional<std::uint64_t> frames_bytes;  ///< at the end: frames handed over, uncompressed
  std::optional<std::uint64_t> stored_bytes;  ///< at the end: what reached the file for them
};

/// What a reader found of a session whose writer died (Session::open marks it).
struct Interruption {
  std::string found_utc;
  std::uint64_t ticks_recovered = 0;
  std::optional<double> first_t_s, last_t_s;
  std::uint64_t corrupt_frames = 0, corrupt_blocks = 0, torn_bytes = 0, missing_records = 0;
};

struct Manifest {
  int format_version = kManifestFormatVersion;
  std::string software_version;
  std::string therapy;
  std::string script_path, script_sha256, script_text;
  std::string patient_id;  ///< the patient's folder name ("anonymous" without a profile)
  std::string plant_kind;  ///< "sim" or "device"
  std::string plant_model;
  std::string controller;
  nlohmann::json controller_settings = nlohmann::json::object();
  std::optional<std::uint64_t> seed;
  double control_period_s = 0.01;
  std::string start_utc;
  std::optional<std::string> end_utc;  ///< null while running (or when the end is unknown)
  bool end_utc_estimated = false;      ///< end_utc is the telemetry's last write (interrupted)
  Outcome outcome = Outcome::running;
  SessionCounts counts;
  ManifestTelemetry telemetry;
  nlohmann::json summary = nlohmann::json::object();  ///< the loop's summary (report keys)
  nlohmann::json metrics;   ///< compact tracking figures at the end (null before)
  nlohmann::json clinical;  ///< range figures (clinical.hpp range_json; null before)
  std::optional<Interruption> interrupted;
  std::optional<std::string> io_error;              ///< the first write error of the recorder
  nlohmann::json extra = nlohmann::json::object();  ///< unknown keys of this version, kept
};

/// The manifest of a session that has just started.
Manifest initial_manifest(const SessionInfo& info, std::string_view patient_folder,
                          std::chrono::system_clock::time_point start, ManifestTelemetry telemetry);

/// Fills the end of a manifest: outcome, end time, counts and the caller's summary.
void finish_manifest(Manifest& manifest, Outcome outcome, std::chrono::system_clock::time_point end,
                     const SessionCounts& counts, const nlohmann::json& summary);

nlohmann::json to_json(const Manifest& manifest);
nlohmann::json to_json(const Interruption& interruption);

/// Reads a manifest; on failure the text names the field and says what is wrong with it, and
/// a manifest of a newer format version is refused.
std::optional<std::string> parse_manifest(const nlohmann::json& json, Manifest& out);

/// A number among a manifest's figures (`metrics`, `summary`) by its report key; nullopt when
/// absent or not a number (a session recorded before the figure existed).
std::optional<double> figure(const nlohmann::json& figures, std::string_view key);

/// Checks what every reader relies on (parse_manifest without keeping the result).
std::optional<std::string> validate_manifest(const nlohmann::json& manifest);

}  // namespace dorsa::sessions
