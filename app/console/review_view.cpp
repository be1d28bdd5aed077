#include "app/console/review_view.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "sessions/columns.hpp"
#include "sessions/metrics.hpp"
#include "sessions/report.hpp"

namespace dorsa::app::console {

std::string figure(const nlohmann::json& value, int digits, bool unicode) {
  if (value.is_number()) return fmt::format("{:.{}f}", value.get<double>(), digits);
  if (value.is_string()) return value.get<std::string>();
  if (value.is_boolean()) return value.get<bool>() ? "yes" : "no";
  return unicode ? "\u2014" : "-";
}

ReviewView review_session(const sessions::Session& session, bool unicode) {
  ReviewView view;
  const sessions::Metrics metrics = sessions::compute_metrics(session.telemetry());
  view.report = sessions::report_json(session, metrics);
  const nlohmann::json& r = view.report;
  const auto value = [&](const char* key) { return r.contains(key) ? r[key] : nlohmann::json(); };
  const char* deg = unicode ? "\u00b0" : " deg";
  view.summary = {
      {"therapy", figure(value("therapy"), 0, unicode)},
      {"patient", figure(value("patient"), 0, unicode)},
      {"outcome", figure(value("outcome"), 0, unicode)},
      {"start (UTC)", figure(value("start_utc"), 0, unicode)},
      {"duration", figure(value("duration_s"), 2, unicode) + " s"},
      {"eq. 31 max, settled", figure(value("mse_eq31_max_settled"), 4, unicode) +
                                  (unicode ? " deg\u00b2+(deg/s)\u00b2" : " deg^2+(deg/s)^2")},
      {"RMS error, settled", figure(value("rms_error_deg"), 4, unicode) + deg},
      {"max error, settled", figure(value("max_abs_error_deg"), 4, unicode) + deg + " (" +
                                 figure(value("max_abs_error_joint"), 0, unicode) + ")"},
      {"convergence (0.25\u00b0 band)", figure(value("convergence_time_s"), 2, unicode) + " s"},
      {"pauses",
       figure(value("pauses"), 0, unicode) + ", " + figure(value("paused_s"), 2, unicode) + " s"},
      {"overruns", figure(value("overruns"), 0, unicode)},
  };
  if (!unicode) view.summary[8].first = "convergence (0.25 deg band)";
  if (r.contains("end_reason") && r["end_reason"].is_object())
    view.summary.emplace_back(
        "ended because",
        figure(r["end_reason"].value("kind", nlohmann::json()), 0, unicode) + ": " +
            figure(r["end_reason"].value("message", nlohmann::json()), 0, unicode));
  if (r.contains("max_pad_force_N") && r["max_pad_force_N"].is_array()) {
    std::string pads;
    for (const auto& f : r["max_pad_force_N"])
      pads += (pads.empty() ? "" : " ") + figure(f, 1, unicode);
    view.summary.emplace_back("max pad forces (N)", pads);
  }
  if (r.contains("joints") && r["joints"].is_array())
    for (const auto& j : r["joints"])
      view.joints.push_back(
          {j.value("name", std::string("?")),
           figure(j.value("rms_error_deg", nlohmann::json()), 4, unicode),
           figure(j.value("max_abs_error_deg", nlohmann::json()), 4, unicode),
           figure(j.value("rms_velocity_error_deg_s", nlohmann::json()), 3, unicode),
           figure(j.value("hold_peak_to_peak_deg", nlohmann::json()), 4, unicode)});

  const sessions::TelemetryFile& telemetry = session.telemetry();
  const sessions::Schema& schema = telemetry.schema();
  const sessions::StandardColumnIds ids = sessions::StandardColumnIds::resolve(schema);
  telemetry.for_each([&](std::uint32_t, const std::byte* record) {
    const double nan = std::nan("");
    view.t_s.push_back(ids.t_s ? sessions::read_value(schema, record, *ids.t_s) : nan);
    view.eq31.push_back(sessions::mse_eq31(ids, schema, record).value_or(nan));
    double error = nan, pad = nan;
    for (std::size_t j = 0; j < kJointCount; ++j)
      if (ids.meas_deg[j] && ids.ref_deg[j]) {
        const double e = std::abs(sessions::read_value(schema, record, *ids.meas_deg[j]) -
                                  sessions::read_value(schema, record, *ids.ref_deg[j]));
        if (!(e <= error)) error = e;
      }
    for (std::size_t p = 0; p < kPadCount; ++p)
      if (ids.pad_N[p]) {
        const double f = std::abs(sessions::read_value(schema, record, *ids.pad_N[p]));
        if (!(f <= pad)) pad = f;
      }
    view.max_error_deg.push_back(error);
    view.max_pad_N.push_back(pad);
  });

  std::vector<nlohmann::json> events;
  std::uint64_t bad = 0;
  if (session.read_events(events, bad).ok())
    for (const nlohmann::json& e : events)
      view.events.push_back(fmt::format("{:>9.2f}  {:<15} {}", e.value("t", 0.0),
                                        e.value("kind", std::string("?")),
                                        e.value("message", std::string())));
  return view;
}

std::vector<std::string> listing_lines(const std::vector<sessions::ListedSession>& sessions) {
  std::vector<std::string> lines;
  std::istringstream in(sessions::format_listing(sessions));
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  return lines;
}

}  // namespace dorsa::app::console
