#include "sessions/progress.hpp"

#include <algorithm>
#include <optional>

#include "dsl/plan/event_kind.hpp"
#include "sessions/clinical.hpp"
#include "sessions/report_keys.hpp"
#include "sessions/session_paths.hpp"
#include "sessions/session_reader.hpp"

namespace dorsa::sessions {

namespace fs = std::filesystem;
using nlohmann::json;

ProgressEntry progress_entry(const fs::path& folder, const std::string& relative) {
  ProgressEntry e;
  e.session = relative;
  e.start_utc = folder.filename().string().substr(0, 15);
  Session session;
  if (const Status s = Session::open(folder, session); !s.ok()) {
    e.problem = s.error;
    return e;
  }
  const Manifest& m = session.manifest();
  e.start_utc = m.start_utc;
  e.therapy = m.therapy;
  e.outcome = session.writer_alive() ? "recording" : std::string{outcome_name(m.outcome)};
  e.duration_s = figure(m.metrics, key::duration_s);
  e.rms_error_deg = figure(m.metrics, key::rms_error_deg);
  e.max_abs_error_deg = figure(m.metrics, key::max_abs_error_deg);
  e.range = parse_range_json(m.clinical);
  if (!e.range) {
    // Recorded before the manifest kept these figures: read them from the telemetry once.
    RangeAccumulator range{session.telemetry().schema()};
    session.telemetry().for_each([&](std::uint32_t, const std::byte* r) { range.add(r); });
    e.range = range.result();
  }
  std::vector<json> events;
  std::uint64_t bad = 0;
  if (session.read_events(events, bad).ok())
    for (const json& ev : events) {
      const std::string kind = ev.value("kind", std::string{});
      if (kind == event_name(EventKind::force_hold)) ++e.force_holds;
      if (abandons_movement(kind)) ++e.abandoned;
      if (identifies_stiffness(kind) && ev.contains("details"))
        e.identified_stiffness = ev["details"];
    }
  if (const auto it = m.summary.find(key::identified_stiffness); it != m.summary.end())
    e.identified_stiffness = *it;
  return e;
}

Status patient_progress(const fs::path& root, const std::string& patient_id,
                        std::vector<ProgressEntry>& out) {
  out.clear();
  const std::string name = patient_folder_name(patient_id);
  const fs::path folder = root / name;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return Status::success();
  std::vector<fs::path> folders;
  for (fs::directory_iterator it{folder, ec}, end; !ec && it != end; it.increment(ec))
    if (it->is_directory(ec)) folders.push_back(it->path());
  if (ec) return Status::failure(errno_message("cannot list", folder, ec.value()));
  for (const fs::path& f : folders)
    out.push_back(progress_entry(f, name + "/" + f.filename().string()));
  std::sort(out.begin(), out.end(), [](const ProgressEntry& a, const ProgressEntry& b) {
    return a.start_utc != b.start_utc ? a.start_utc < b.start_utc : a.session < b.session;
  });
  return Status::success();
}

}  // namespace dorsa::sessions
