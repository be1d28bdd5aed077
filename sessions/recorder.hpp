// The session recorder: makes the session folder, takes one telemetry record per tick from the
// control thread without ever blocking it, and writes files on a thread of its own.
//
//   control thread ── push(record) ──▶ bounded SPSC ring (boost::lockfree::spsc_queue) ──┐
//   any thread ───── event(...) ────▶ bounded lock-free queue of fixed-size slots ──────┤
//                                                          recorder thread ◀────────────┘
//                                          telemetry.dtlm, events.jsonl (write(2), fdatasync)
//
// Crash safety: records reach the kernel whenever flush_session_s of session time has gathered
// or flush_wall_s of wall time has passed, whichever comes first, and are fdatasync'ed every
// sync_wall_s (by a syncer thread, so a slow disk never holds up the draining); so a SIGKILL at any
// moment loses at most the last second of telemetry (it is measured in
// tests/sessions/crash_safety_test.cpp). A `lock` file held with flock tells readers that the
// writer is alive; the next reader of a dead session marks it `interrupted`.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "sessions/columns.hpp"
#include "sessions/manifest.hpp"
#include "sessions/metrics.hpp"
#include "sessions/posix_file.hpp"
#include "sessions/telemetry_file.hpp"

namespace dorsa::sessions {

struct RecorderOptions {
  std::size_t ring_records = 4096;  ///< ring capacity: 41 s at 100 Hz, 1 s at 40× real time
  std::size_t event_slots = 256;    ///< events waiting to be written
  double flush_session_s = 0.25;    ///< hand records to the kernel once this much session time…
  double flush_wall_s = 0.25;       ///< …or this much wall time has gathered
  double sync_wall_s = 1.0;         ///< fdatasync period: what a power loss may cost
  std::chrono::microseconds poll_interval{2000};  ///< the recorder thread's sleep when idle
  /// Start time naming the folder and the manifest; now when unset (tests fix it).
  std::optional<std::chrono::system_clock::time_point> start_time;
  MetricsOptions metrics;  ///< settings of the figures kept in the final manifest
  /// zstd: format version 2, compressed blocks (one per flush); none: version 1, plain frames.
  /// Either way the compression runs on the recorder thread, never on the control thread.
  TelemetryCompression compression = TelemetryCompression::zstd;
  int compression_level = 3;  ///< zstd's level; 3 keeps up with 40× real time with room to spare
};

/// How a session ended, as the caller knows it.
struct SessionEnd {
  Outcome outcome = Outcome::completed;
  std::uint64_t overruns = 0;                         ///< from the loop's pacing
  nlohmann::json summary = nlohmann::json::object();  ///< anything the caller wants kept
};

class SessionRecorder {
 public:
  /// Makes root/PATIENT/DATE-TIME-SCRIPT/ with its lock, telemetry header, event log and first
  /// manifest (outcome `running`), then starts the recorder thread.
  static Status create(const std::filesystem::path& root, const SessionInfo& info,
                       std::vector<Column> columns, const RecorderOptions& options,
                       std::unique_ptr<SessionRecorder>& out);

  /// Finishes as `failed` when finish() was not called (an exception unwound the caller).
  ~SessionRecorder();
  SessionRecorder(const SessionRecorder&) = delete;
  SessionRecorder& operator=(const SessionRecorder&) = delete;

  const std::filesystem::path& folder() const { return folder_; }
  const Schema& schema() const { return schema_; }
  Record make_record() const { return Record{schema_}; }

  /// Wait-free, allocation-free; from one thread only (the control thread). False when the ring
  /// was full: the record is dropped and counted, and the recorder logs an event.
  bool push(const Record& record) noexcept { return push(record.bytes()); }
  bool push(std::span<const std::byte> record) noexcept;

  /// Lock-free and allocation-free from any thread. `details_json` must be a JSON object's text
  /// (empty: {}); text beyond a slot (kind 31, message 255, details 1023 bytes) is cut and the
  /// event marked truncated. False when the event queue was full (the event is counted dropped).
  bool event(double t_s, std::string_view kind, std::string_view message,
             std::string_view details_json = {}) noexcept;
  /// Convenience for threads that may allocate (not the control thread).
  bool event_json(double t_s, std::string_view kind, std::string_view message,
                  const nlohmann::json& details);

  std::uint64_t pushed() const { return pushed_.load(std::memory_order_relaxed); }
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

  /// Drains everything, syncs and closes the files, writes the final manifest atomically and
  /// releases the lock. Later calls return the first call's status.
  Status finish(const SessionEnd& end);

 private:
  struct Impl;
  explicit SessionRecorder(Schema schema);

  std::unique_ptr<Impl> impl_;
  std::filesystem::path folder_;
  Schema schema_;
  std::atomic<std::uint64_t> pushed_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

/// File names inside a session folder.
inline constexpr std::string_view kManifestFile = "manifest.json";
inline constexpr std::string_view kTelemetryFile = "telemetry.dtlm";
inline constexpr std::string_view kEventsFile = "events.jsonl";
inline constexpr std::string_view kLockFile = "lock";

/// The figures a listing needs, as kept in a manifest's "metrics".
nlohmann::json compact_metrics_json(const Metrics& metrics);

}  // namespace dorsa::sessions
