#include "sessions/recorder.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>
#include <type_traits>

#include <boost/lockfree/queue.hpp>
#include <boost/lockfree/spsc_queue.hpp>
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include "dsl/plan/event_kind.hpp"
#include "sessions/clinical.hpp"
#include "sessions/report_keys.hpp"
#include "sessions/session_paths.hpp"
#include "sessions/telemetry_file.hpp"

namespace dorsa::sessions {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

/// One event as it waits in the queue: fixed size, so that posting it never allocates.
struct EventSlot {
  double t_s;
  std::uint16_t kind_bytes, message_bytes, details_bytes;
  bool truncated;
  char kind[31];
  char message[255];
  char details[1023];
};
static_assert(std::is_trivially_copyable_v<EventSlot>);

std::uint16_t copy_text(std::string_view text, char* into, std::size_t capacity, bool& truncated) {
  const std::size_t n = std::min(text.size(), capacity);
  truncated = truncated || n < text.size();
  std::memcpy(into, text.data(), n);
  return static_cast<std::uint16_t>(n);
}

double seconds_since(Clock::time_point since, Clock::time_point now) {
  return std::chrono::duration<double>(now - since).count();
}

}  // namespace

struct SessionRecorder::Impl {
  Impl(const Schema& schema, const RecorderOptions& options, double period_s)
      : schema(schema),
        options(options),
        period_s(period_s),
        frame(frame_bytes(schema)),
        ring_frame(kFrameSeqBytes + schema.record_bytes()),
        ring(options.ring_records * (kFrameSeqBytes + schema.record_bytes())),
        events(options.event_slots),
        metrics(schema, period_s, options.metrics),
        t_column(schema.find("t_s")),
        encoder(frame_bytes(schema), options.compression_level),
        range(schema) {}

  const Schema& schema;
  RecorderOptions options;
  double period_s;
  std::size_t frame;       ///< bytes of a frame on disk
  std::size_t ring_frame;  ///< bytes of a frame in the ring (no CRC yet)

  boost::lockfree::spsc_queue<std::byte> ring;
  boost::lockfree::queue<EventSlot, boost::lockfree::fixed_sized<true>> events;
  std::atomic<std::uint64_t> dropped_events{0};

  fs::path folder;
  FileDescriptor lock_fd, telemetry_fd, events_fd;
  Manifest manifest;

  // Recorder thread only.
  MetricsAccumulator metrics;
  std::optional<std::size_t> t_column;
  std::vector<std::byte> pending;  ///< sealed frames not yet handed to the kernel
  std::uint64_t pending_frames = 0;
  double pending_first_t = 0.0, last_t = 0.0;
  std::uint64_t written_records = 0;
  BlockEncoder encoder;            ///< version 2 blocks
  RangeAccumulator range;          ///< the clinical figures `dorsa progress` reads
  std::uint64_t raw_bytes = 0;     ///< frames handed over, before compression
  std::uint64_t stored_bytes = 0;  ///< what reached the file for them
  std::uint64_t events_written = 0;
  std::uint64_t dropped_reported = 0;
  Clock::time_point last_flush, last_sync, last_drop_report;
  bool unsynced = false;
  std::string io_error;  ///< first write error; read by finish() after the join

  // The syncer thread: fdatasync can wait long on a busy disk, so the thread that drains the
  // ring only asks for it and goes on writing.
  std::thread syncer;
  std::mutex sync_mutex;
  std::condition_variable sync_wanted;
  bool sync_requested = false, sync_stop = false;
  std::string sync_error;  ///< guarded by sync_mutex

  std::atomic<bool> stop{false};
  Outcome end_outcome = Outcome::failed;  ///< set by finish() before `stop`
  std::thread thread;
  std::mutex finish_mutex;
  std::optional<Status> finished;

  void run(const std::atomic<std::uint64_t>& dropped_records);
  bool drain_records();
  bool drain_events();
  void report_drops(std::uint64_t dropped_total, Clock::time_point now, bool force);
  void flush(Clock::time_point now);
  void sync(Clock::time_point now);
  void request_sync(Clock::time_point now);
  void run_syncer();
  void write_event_line(double t_s, std::string_view kind, std::string_view message, json details);
  void fail(const Status& status) {
    if (io_error.empty()) io_error = status.error;
  }
};

SessionRecorder::SessionRecorder(Schema schema) : schema_(std::move(schema)) {}

SessionRecorder::~SessionRecorder() {
  if (impl_) finish(SessionEnd{Outcome::failed, 0, json{{"reason", "recorder destroyed early"}}});
}

Status SessionRecorder::create(const fs::path& root, const SessionInfo& info,
                               std::vector<Column> columns, const RecorderOptions& options,
                               std::unique_ptr<SessionRecorder>& out) {
  if (root.empty())
    return Status::failure("no sessions folder (set DORSA_HOME or HOME, or --sessions)");
  if (columns.empty()) return Status::failure("a session needs at least one telemetry column");
  if (!(info.control_period_s > 0.0) || !std::isfinite(info.control_period_s))
    return Status::failure("the control period must be positive");
  if (options.ring_records == 0 || options.event_slots == 0 || options.event_slots > 65535)
    return Status::failure("ring_records must be ≥ 1 and event_slots in 1…65535");
  for (std::size_t i = 0; i < columns.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (columns[i].name == columns[k].name)
        return Status::failure(fmt::format("telemetry column {} appears twice", columns[i].name));

  std::unique_ptr<SessionRecorder> recorder{new SessionRecorder(Schema{std::move(columns)})};
  auto impl = std::make_unique<Impl>(recorder->schema_, options, info.control_period_s);

  const auto start = options.start_time.value_or(std::chrono::system_clock::now());
  const std::string patient = patient_folder_name(info.patient_id);
  if (Status s = create_session_folder(root, patient, session_folder_name(start, info.script_path),
                                       impl->folder);
      !s.ok())
    return s;

  // The lock first: a reader that finds `running` in the manifest must find the lock held.
  const fs::path lock_path = impl->folder / kLockFile;
  if (Status s = open_private_file(lock_path, true, false, impl->lock_fd); !s.ok()) return s;
  if (::flock(impl->lock_fd.get(), LOCK_EX | LOCK_NB) != 0)
    return Status::failure(errno_message("cannot lock", lock_path, errno));
  const std::string pid = fmt::format("{}\n", ::getpid());
  if (Status s = write_all(impl->lock_fd.get(), pid.data(), pid.size(), lock_path); !s.ok())
    return s;

  const fs::path telemetry_path = impl->folder / kTelemetryFile;
  if (Status s = open_private_file(telemetry_path, true, true, impl->telemetry_fd); !s.ok())
    return s;
  const std::string header =
      encode_telemetry_header(recorder->schema_, info.control_period_s, options.compression);
  if (Status s = write_all(impl->telemetry_fd.get(), header.data(), header.size(), telemetry_path);
      !s.ok())
    return s;
  if (::fsync(impl->telemetry_fd.get()) != 0)
    return Status::failure(errno_message("cannot sync", telemetry_path, errno));

  if (Status s = open_private_file(impl->folder / kEventsFile, true, true, impl->events_fd);
      !s.ok())
    return s;

  const bool zstd = options.compression == TelemetryCompression::zstd;
  ManifestTelemetry telemetry;
  telemetry.file = kTelemetryFile;
  telemetry.format = "dorsa-telemetry";
  telemetry.format_version = zstd ? kTelemetryFormatVersion : kTelemetryFormatVersionPlain;
  telemetry.columns = recorder->schema_.size();
  telemetry.record_bytes = recorder->schema_.record_bytes();
  telemetry.frame_bytes = frame_bytes(recorder->schema_);
  telemetry.compression = zstd ? "zstd" : "none";
  impl->manifest = initial_manifest(info, patient, start, std::move(telemetry));
  if (Status s =
          write_file_atomic(impl->folder / kManifestFile, to_json(impl->manifest).dump(2) + "\n");
      !s.ok())
    return s;

  // Touch every page of the ring once now, so that the control thread's first lap through it
  // does not take a page fault per few records.
  {
    const std::vector<std::byte> zeros(impl->ring_frame);
    while (impl->ring.write_available() >= impl->ring_frame)
      impl->ring.push(zeros.data(), zeros.size());
    impl->ring.reset();  // no other thread runs yet
  }
  impl->pending.reserve(impl->frame * 256);
  const auto now = Clock::now();
  impl->last_flush = impl->last_sync = impl->last_drop_report = now;
  recorder->folder_ = impl->folder;
  Impl* raw = impl.get();
  const std::atomic<std::uint64_t>& dropped = recorder->dropped_;
  impl->syncer = std::thread([raw] { raw->run_syncer(); });
  impl->thread = std::thread([raw, &dropped] { raw->run(dropped); });
  recorder->impl_ = std::move(impl);
  out = std::move(recorder);
  return Status::success();
}

bool SessionRecorder::push(std::span<const std::byte> record) noexcept {
  const std::uint64_t seq = pushed_.load(std::memory_order_relaxed);
  pushed_.store(seq + 1, std::memory_order_relaxed);
  Impl& impl = *impl_;
  // One producer: the space seen here can only grow until both pushes below are done, and the
  // consumer pops a frame only once all of it is there.
  if (record.size() != schema_.record_bytes() || impl.ring.write_available() < impl.ring_frame) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  std::array<std::byte, kFrameSeqBytes> seq_bytes;
  for (std::size_t i = 0; i < kFrameSeqBytes; ++i)
    seq_bytes[i] = static_cast<std::byte>((seq >> (8 * i)) & 0xFFu);
  impl.ring.push(seq_bytes.data(), seq_bytes.size());
  impl.ring.push(record.data(), record.size());
  return true;
}

bool SessionRecorder::event(double t_s, std::string_view kind, std::string_view message,
                            std::string_view details_json) noexcept {
  if (!impl_) return false;
  EventSlot slot;
  slot.t_s = t_s;
  slot.truncated = false;
  slot.kind_bytes = copy_text(kind, slot.kind, sizeof slot.kind, slot.truncated);
  slot.message_bytes = copy_text(message, slot.message, sizeof slot.message, slot.truncated);
  slot.details_bytes = copy_text(details_json, slot.details, sizeof slot.details, slot.truncated);
  if (!impl_->events.bounded_push(slot)) {
    impl_->dropped_events.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  return true;
}

bool SessionRecorder::event_json(double t_s, std::string_view kind, std::string_view message,
                                 const json& details) {
  return event(t_s, kind, message, std::string_view{details.dump()});
}

void SessionRecorder::Impl::run(const std::atomic<std::uint64_t>& dropped_records) {
  for (;;) {
    // Read the flag before draining: what was pushed before finish() set it is drained below.
    const bool stopping = stop.load(std::memory_order_acquire);
    const bool got_records = drain_records();
    const bool got_events = drain_events();
    const auto now = Clock::now();
    report_drops(dropped_records.load(std::memory_order_relaxed), now, stopping);
    const double pending_session_s =
        pending_frames == 0 ? 0.0
                            : (t_column ? last_t - pending_first_t + period_s
                                        : static_cast<double>(pending_frames) * period_s);
    if (pending_frames > 0 && (stopping || pending_session_s >= options.flush_session_s ||
                               seconds_since(last_flush, now) >= options.flush_wall_s))
      flush(now);
    if (unsynced && !stopping && seconds_since(last_sync, now) >= options.sync_wall_s)
      request_sync(now);
    if (stopping && ring.read_available() < ring_frame && events.empty()) break;
    if (!got_records && !got_events) std::this_thread::sleep_for(options.poll_interval);
  }
  write_event_line(last_t, event_name(EventKind::session_end),
                   fmt::format("session ended: {}", outcome_name(end_outcome)),
                   json{{"outcome", outcome_name(end_outcome)}, {"records", written_records}});
  sync(Clock::now());
}

bool SessionRecorder::Impl::drain_records() {
  bool any = false;
  while (ring.read_available() >= ring_frame) {
    const std::size_t at = pending.size();
    pending.resize(at + frame);
    ring.pop(pending.data() + at, ring_frame);
    seal_frame({pending.data() + at, frame});
    const std::byte* record = pending.data() + at + kFrameSeqBytes;
    const double t = t_column ? read_value(schema, record, *t_column) : 0.0;
    if (pending_frames == 0) pending_first_t = t;
    last_t = t;
    ++pending_frames;
    metrics.add(record);
    range.add(record);
    any = true;
    // Never hold more than a flush's worth when the loop runs far faster than real time.
    if (t_column && last_t - pending_first_t + period_s >= options.flush_session_s) break;
  }
  return any;
}

bool SessionRecorder::Impl::drain_events() {
  bool any = false;
  EventSlot slot;
  while (events.pop(slot)) {
    any = true;
    json details = json::object();
    bool truncated = slot.truncated;
    const std::string_view text{slot.details, slot.details_bytes};
    if (!text.empty()) {
      details = json::parse(text, nullptr, false);
      if (details.is_discarded() || !details.is_object()) {
        details = json{{"text", std::string{text}}};
        if (!truncated) details["not_json_object"] = true;
      }
    }
    if (truncated) details["truncated"] = true;
    write_event_line(slot.t_s, {slot.kind, slot.kind_bytes}, {slot.message, slot.message_bytes},
                     std::move(details));
  }
  return any;
}

void SessionRecorder::Impl::write_event_line(double t_s, std::string_view kind,
                                             std::string_view message, json details) {
  // Session time to the microsecond: t = k·T is exact only in decimal (1708 × 0.01 is
  // 17.080000000000002 in binary), and the log is read by people.
  const json line{{"t", std::round(t_s * 1e6) / 1e6},
                  {"wall_utc", utc_iso8601(std::chrono::system_clock::now())},
                  {"kind", kind},
                  {"message", message},
                  {"details", std::move(details)}};
  // dump() would throw on invalid UTF-8 from a caller: replace it instead.
  const std::string text = line.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
  if (!io_error.empty()) return;
  if (Status s = write_all(events_fd.get(), text.data(), text.size(), folder / kEventsFile);
      !s.ok()) {
    fail(s);
    return;
  }
  ++events_written;
  unsynced = true;
}

void SessionRecorder::Impl::report_drops(std::uint64_t dropped_total, Clock::time_point now,
                                         bool force) {
  if (dropped_total == dropped_reported) return;
  // One event a second at most: a disk that cannot keep up must not also flood the log.
  if (!force && seconds_since(last_drop_report, now) < 1.0) return;
  write_event_line(last_t, event_name(EventKind::records_dropped),
                   "the recorder fell behind: telemetry records were dropped",
                   json{{"dropped", dropped_total - dropped_reported}, {"total", dropped_total}});
  dropped_reported = dropped_total;
  last_drop_report = now;
}

void SessionRecorder::Impl::flush(Clock::time_point now) {
  if (io_error.empty()) {
    std::span<const std::byte> bytes{pending};
    if (options.compression == TelemetryCompression::zstd) bytes = encoder.encode(bytes);
    // One write(2) a block: a kill cannot tear it (a power loss can, and the reader copes).
    if (Status s =
            write_all(telemetry_fd.get(), bytes.data(), bytes.size(), folder / kTelemetryFile);
        s.ok()) {
      raw_bytes += pending.size();
      stored_bytes += bytes.size();
      written_records += pending_frames;
      unsynced = true;
    } else {
      fail(s);
    }
  }
  pending.clear();
  pending_frames = 0;
  last_flush = now;
}

void SessionRecorder::Impl::request_sync(Clock::time_point now) {
  {
    std::lock_guard guard{sync_mutex};
    sync_requested = true;
  }
  sync_wanted.notify_one();
  unsynced = false;
  last_sync = now;
}

void SessionRecorder::Impl::run_syncer() {
  std::unique_lock lock{sync_mutex};
  for (;;) {
    sync_wanted.wait(lock, [this] { return sync_requested || sync_stop; });
    if (!sync_requested) return;
    sync_requested = false;
    lock.unlock();
    std::string error;
    for (const auto& [fd, name] :
         {std::pair{telemetry_fd.get(), kTelemetryFile}, std::pair{events_fd.get(), kEventsFile}})
      if (::fdatasync(fd) != 0 && error.empty())
        error = errno_message("cannot sync", folder / name, errno);
    lock.lock();
    if (sync_error.empty()) sync_error = error;
  }
}

void SessionRecorder::Impl::sync(Clock::time_point now) {
  for (const auto& [fd, name] :
       {std::pair{telemetry_fd.get(), kTelemetryFile}, std::pair{events_fd.get(), kEventsFile}})
    if (::fdatasync(fd) != 0 && io_error.empty())
      fail(Status::failure(errno_message("cannot sync", folder / name, errno)));
  unsynced = false;
  last_sync = now;
}

Status SessionRecorder::finish(const SessionEnd& end) {
  if (!impl_) return Status::failure("the session was never created");
  Impl& impl = *impl_;
  std::lock_guard guard{impl.finish_mutex};
  if (impl.finished) return *impl.finished;

  impl.end_outcome = end.outcome;
  impl.stop.store(true, std::memory_order_release);
  if (impl.thread.joinable()) impl.thread.join();  // its last act: a blocking fdatasync
  {
    std::lock_guard sync_guard{impl.sync_mutex};
    impl.sync_stop = true;
  }
  impl.sync_wanted.notify_one();
  if (impl.syncer.joinable()) impl.syncer.join();
  if (impl.io_error.empty()) impl.io_error = impl.sync_error;
  impl.telemetry_fd.close();
  impl.events_fd.close();

  SessionCounts counts;
  counts.ticks = pushed();
  counts.written_records = impl.written_records;
  counts.dropped_records = dropped();
  counts.overruns = end.overruns;
  counts.events = impl.events_written;
  counts.dropped_events = impl.dropped_events.load();
  finish_manifest(impl.manifest, end.outcome, std::chrono::system_clock::now(), counts,
                  end.summary);
  impl.manifest.metrics = compact_metrics_json(impl.metrics.result());
  impl.manifest.clinical = range_json(impl.range.result());
  impl.manifest.telemetry.frames_bytes = impl.raw_bytes;
  impl.manifest.telemetry.stored_bytes = impl.stored_bytes;
  if (!impl.io_error.empty()) impl.manifest.io_error = impl.io_error;

  Status status = impl.io_error.empty() ? Status::success() : Status::failure(impl.io_error);
  const Status written = write_file_atomic(
      impl.folder / kManifestFile,
      to_json(impl.manifest).dump(2, ' ', false, json::error_handler_t::replace) + "\n");
  if (status.ok() && !written.ok()) status = written;
  impl.lock_fd.close();  // releases the flock: the session is closed
  impl.finished = status;
  return status;
}

json compact_metrics_json(const Metrics& m) {
  const json all = metrics_json(m);
  json compact = json::object();
  for (std::string_view k : kCompactMetricKeys)
    compact[std::string{k}] = all.at(std::string{k});
  return compact;
}

}  // namespace dorsa::sessions
