// Opening a session folder for reading: its manifest, telemetry and event log. A session whose
// writer died (outcome `running`, lock not held) is marked `interrupted` on the way, atomically,
// with when it was found and how much telemetry survived.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sessions/manifest.hpp"
#include "sessions/posix_file.hpp"
#include "sessions/telemetry_file.hpp"

namespace dorsa::sessions {

struct OpenOptions {
  bool recover = true;  ///< mark a dead `running` session `interrupted`
};

class Session {
 public:
  /// Errors name the folder and say what is missing or damaged.
  static Status open(const std::filesystem::path& folder, Session& out, OpenOptions options = {});

  const std::filesystem::path& folder() const { return folder_; }
  const Manifest& manifest() const { return manifest_; }
  Outcome outcome() const;
  bool writer_alive() const { return writer_alive_; }  ///< the writing process holds the lock
  bool marked_interrupted() const { return marked_interrupted_; }  ///< by this open
  const TelemetryFile& telemetry() const { return telemetry_; }

  /// The event log, one object per line; a torn last line (a crash mid-write) is skipped and
  /// counted, as is any other line that is not a JSON object.
  Status read_events(std::vector<nlohmann::json>& events, std::uint64_t& bad_lines) const;

 private:
  Status mark_interrupted();

  std::filesystem::path folder_;
  Manifest manifest_;
  TelemetryFile telemetry_;
  bool writer_alive_ = false;
  bool marked_interrupted_ = false;
};

/// Reads and checks a manifest.json (parse_manifest); errors name the file.
Status read_manifest(const std::filesystem::path& folder, Manifest& out);

}  // namespace dorsa::sessions
