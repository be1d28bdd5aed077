#include "sessions/session_reader.hpp"

#include <cerrno>
#include <chrono>

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dsl/plan/event_kind.hpp"
#include "sessions/clinical.hpp"
#include "sessions/metrics.hpp"
#include "sessions/recorder.hpp"
#include "sessions/report_keys.hpp"

namespace dorsa::sessions {

namespace fs = std::filesystem;
using nlohmann::json;

Status read_manifest(const fs::path& folder, Manifest& out) {
  const fs::path path = folder / kManifestFile;
  std::error_code ec;
  if (!fs::exists(path, ec))
    return Status::failure(
        fmt::format("{}: no {} (not a session folder, or its creation was cut short)",
                    folder.string(), kManifestFile));
  std::string text;
  if (Status s = read_file(path, text); !s.ok()) return s;
  json manifest = json::parse(text, nullptr, false);
  if (manifest.is_discarded())
    return Status::failure(fmt::format("{}: damaged manifest: not valid JSON", path.string()));
  if (auto problem = parse_manifest(manifest, out))
    return Status::failure(fmt::format("{}: damaged manifest: {}", path.string(), *problem));
  return Status::success();
}

Outcome Session::outcome() const {
  return manifest_.outcome;
}

Status Session::open(const fs::path& folder, Session& out, OpenOptions options) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    return Status::failure(fmt::format("{}: no such session folder", folder.string()));
  Session session;
  session.folder_ = folder;
  if (Status s = read_manifest(folder, session.manifest_); !s.ok()) return s;

  // Taking the lock proves the writer dead; holding it while marking keeps two readers from
  // marking at once.
  FileDescriptor lock{::open((folder / kLockFile).c_str(), O_RDONLY | O_CLOEXEC)};
  bool locked = false;
  if (lock.valid()) {
    if (::flock(lock.get(), LOCK_EX | LOCK_NB) == 0) {
      locked = true;
    } else if (errno == EWOULDBLOCK) {
      session.writer_alive_ = true;
    } else {
      return Status::failure(errno_message("cannot lock", folder / kLockFile, errno));
    }
  }
  const fs::path telemetry = folder / session.manifest_.telemetry.file;
  if (!fs::exists(telemetry, ec))
    return Status::failure(fmt::format("{}: damaged session: its telemetry {} is missing",
                                       folder.string(), telemetry.filename().string()));
  if (Status s = TelemetryFile::open(telemetry, session.telemetry_); !s.ok()) return s;

  if (options.recover && !session.writer_alive_ && session.outcome() == Outcome::running) {
    if (Status s = session.mark_interrupted(); !s.ok()) return s;
  }
  (void)locked;
  out = std::move(session);
  return Status::success();
}

Status Session::mark_interrupted() {
  std::optional<std::size_t> t_column = telemetry_.schema().find("t_s");
  std::optional<double> first_t, last_t;
  std::uint32_t last_seq = 0;
  MetricsAccumulator metrics{telemetry_.schema(), telemetry_.control_period_s()};
  RangeAccumulator range{telemetry_.schema()};
  const TelemetryScan scan = telemetry_.for_each([&](std::uint32_t seq, const std::byte* record) {
    if (t_column) {
      last_t = read_value(telemetry_.schema(), record, *t_column);
      if (!first_t) first_t = last_t;
    }
    last_seq = seq;
    metrics.add(record);
    range.add(record);
  });

  // The last write to the telemetry is the best estimate of when the writer died.
  struct stat st {};
  std::optional<std::string> end_estimate;
  if (::stat(telemetry_.path().c_str(), &st) == 0)
    end_estimate = utc_iso8601(std::chrono::system_clock::time_point{
        std::chrono::duration_cast<std::chrono::system_clock::duration>(
            std::chrono::seconds{st.st_mtim.tv_sec} +
            std::chrono::nanoseconds{st.st_mtim.tv_nsec})});

  const std::string found = utc_iso8601(std::chrono::system_clock::now());
  Interruption details;
  details.found_utc = found;
  details.ticks_recovered = scan.frames;
  details.first_t_s = first_t;
  details.last_t_s = last_t;
  details.corrupt_frames = scan.corrupt_frames;
  details.corrupt_blocks = scan.corrupt_blocks;
  details.torn_bytes = scan.torn_bytes;
  details.missing_records = scan.missing_seq;
  Manifest manifest = manifest_;
  manifest.outcome = Outcome::interrupted;
  manifest.end_utc = end_estimate;
  manifest.end_utc_estimated = true;
  manifest.interrupted = details;
  manifest.counts.written_records = scan.frames;
  manifest.counts.ticks = scan.frames == 0 ? 0 : static_cast<std::uint64_t>(last_seq) + 1;
  manifest.counts.dropped_records = scan.missing_seq;
  manifest.metrics = compact_metrics_json(metrics.result());
  manifest.clinical = range_json(range.result());

  // The event log first: if we die between the two writes, the next reader marks again.
  const fs::path events = folder_ / kEventsFile;
  FileDescriptor fd{::open(events.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC)};
  if (fd.valid()) {
    bool torn = false;
    struct stat est {};
    if (::fstat(fd.get(), &est) == 0 && est.st_size > 0) {
      // Close a torn last line so that ours stands on its own.
      FileDescriptor rd{::open(events.c_str(), O_RDONLY | O_CLOEXEC)};
      char last = '\n';
      torn = rd.valid() && ::pread(rd.get(), &last, 1, est.st_size - 1) == 1 && last != '\n';
    }
    std::string line = json{
        {"t", last_t ? json(*last_t) : json(nullptr)},
        {"wall_utc", found},
        {"kind", event_name(EventKind::interrupted)},
        {"message", "session found interrupted: its writer ended without closing it"},
        {"details",
         to_json(details)}}.dump();
    line.push_back('\n');
    if (torn) line.insert(line.begin(), '\n');
    if (Status s = write_all(fd.get(), line.data(), line.size(), events); !s.ok()) return s;
    ::fdatasync(fd.get());
  }
  std::string text = to_json(manifest).dump(2);
  text.push_back('\n');
  if (Status s = write_file_atomic(folder_ / kManifestFile, text); !s.ok()) return s;
  manifest_ = std::move(manifest);
  marked_interrupted_ = true;
  return Status::success();
}

Status Session::read_events(std::vector<json>& events, std::uint64_t& bad_lines) const {
  events.clear();
  bad_lines = 0;
  std::string text;
  if (Status s = read_file(folder_ / kEventsFile, text); !s.ok()) return s;
  std::size_t at = 0;
  while (at < text.size()) {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    const std::string_view line{text.data() + at, end - at};
    at = end + 1;
    if (line.empty()) continue;
    json event = json::parse(line, nullptr, false);
    if (event.is_discarded() || !event.is_object()) {
      ++bad_lines;
      continue;
    }
    events.push_back(std::move(event));
  }
  return Status::success();
}

}  // namespace dorsa::sessions
