#include "sessions/listing.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "sessions/metrics.hpp"
#include "sessions/report_keys.hpp"
#include "sessions/session_reader.hpp"

namespace dorsa::sessions {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// "20261212-143005-…" → "2026-12-12T14:30:05Z", else "".
std::string start_from_name(const std::string& name) {
  if (name.size() < 15 || name[8] != '-') return {};
  for (std::size_t i : {0, 1, 2, 3, 4, 5, 6, 7, 9, 10, 11, 12, 13, 14})
    if (name[i] < '0' || name[i] > '9') return {};
  return fmt::format("{}-{}-{}T{}:{}:{}Z", name.substr(0, 4), name.substr(4, 2), name.substr(6, 2),
                     name.substr(9, 2), name.substr(11, 2), name.substr(13, 2));
}

ListedSession describe(const fs::path& folder, const std::string& relative) {
  ListedSession entry;
  entry.folder = folder;
  entry.relative = relative;
  entry.patient = folder.parent_path().filename().string();
  entry.start_utc = start_from_name(folder.filename().string());
  Session session;
  if (Status s = Session::open(folder, session); !s.ok()) {
    entry.problem = s.error;
    return entry;
  }
  const Manifest& m = session.manifest();
  entry.patient = m.patient_id;
  entry.start_utc = m.start_utc;
  entry.therapy = m.therapy;
  entry.script = m.script_path;
  entry.outcome = outcome_name(m.outcome);
  entry.writer_alive = session.writer_alive();
  if (!session.writer_alive() && m.metrics.is_object()) {
    entry.duration_s = figure(m.metrics, key::duration_s);
    entry.max_abs_error_deg = figure(m.metrics, key::max_abs_error_deg);
  } else {
    // Still being written (or an older manifest without figures): compute them now.
    const Metrics metrics = compute_metrics(session.telemetry());
    entry.duration_s = metrics.duration_s;
    entry.max_abs_error_deg = metrics.max_abs_error_deg;
  }
  return entry;
}

}  // namespace

Status list_sessions(const fs::path& root, std::vector<ListedSession>& out) {
  out.clear();
  std::error_code ec;
  if (!fs::is_directory(root, ec))
    return Status::failure(fmt::format("{}: no such sessions folder", root.string()));
  fs::directory_iterator patients{root, ec};
  if (ec) return Status::failure(fmt::format("cannot list {}: {}", root.string(), ec.message()));
  for (const fs::directory_entry& patient : patients) {
    if (!patient.is_directory(ec)) continue;
    fs::directory_iterator runs{patient.path(), ec};
    if (ec) {
      ListedSession entry;
      entry.folder = patient.path();
      entry.relative = patient.path().filename().string();
      entry.problem = fmt::format("cannot list {}: {}", patient.path().string(), ec.message());
      out.push_back(std::move(entry));
      continue;
    }
    for (const fs::directory_entry& run : runs) {
      if (!run.is_directory(ec)) continue;
      out.push_back(describe(
          run.path(), (fs::path{patient.path().filename()} / run.path().filename()).string()));
    }
  }
  std::sort(out.begin(), out.end(), [](const ListedSession& a, const ListedSession& b) {
    return std::tie(a.start_utc, a.relative) < std::tie(b.start_utc, b.relative);
  });
  return Status::success();
}

std::string format_listing(const std::vector<ListedSession>& sessions) {
  std::string out =
      fmt::format("{:<20} {:<12} {:<26} {:<12} {:>10} {:>10}  {}\n", "start (UTC)", "patient",
                  "therapy", "outcome", "duration", "max error", "session");
  for (const ListedSession& s : sessions) {
    std::string start = s.start_utc.substr(0, std::min<std::size_t>(19, s.start_utc.size()));
    std::replace(start.begin(), start.end(), 'T', ' ');
    if (!s.problem.empty()) {
      out += fmt::format("{:<20} {:<12} DAMAGED: {}  {}\n", start.empty() ? "?" : start, s.patient,
                         s.problem, s.relative);
      continue;
    }
    const std::string outcome = s.writer_alive ? "recording" : s.outcome;
    out += fmt::format(
        "{:<20} {:<12} {:<26} {:<12} {:>10} {:>10}  {}\n", start, s.patient,
        s.therapy.size() > 26 ? s.therapy.substr(0, 25) + "~" : s.therapy, outcome,
        s.duration_s ? fmt::format("{:.1f} s", *s.duration_s) : std::string{"-"},
        s.max_abs_error_deg ? fmt::format("{:.3f} deg", *s.max_abs_error_deg) : std::string{"-"},
        s.relative);
  }
  return out;
}

}  // namespace dorsa::sessions
