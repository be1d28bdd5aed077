#include "sessions/report.hpp"

#include <string>
#include <vector>

#include <fmt/format.h>

#include "dsl/plan/event_kind.hpp"
#include "sessions/report_keys.hpp"

namespace dorsa::sessions {

using nlohmann::json;

namespace {

std::string string_or(const json& j, const char* key, std::string fallback = "-") {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>()
                                                                : fallback;
}

std::string num(const std::optional<double>& v, int decimals, std::string_view unit = "") {
  if (!v) return "n/a";
  return unit.empty() ? fmt::format("{:.{}f}", *v, decimals)
                      : fmt::format("{:.{}f} {}", *v, decimals, unit);
}

/// The event log in brief: how many events of each kind, and why the therapy ended early (the
/// first stop, safety stop, emergency stop or fault: the cause, not the drive cut that follows),
/// null when it did not.
struct EventSummary {
  json counts = json::object();
  json end_reason = nullptr;
};

EventSummary summarize_events(const Session& session) {
  EventSummary summary;
  // Every kind this dorsa knows is counted, 0 when absent, so that readers can rely on the keys.
  for (const EventKindInfo& k : kEventKinds)
    summary.counts[std::string{k.name}] = 0;
  std::vector<json> events;
  std::uint64_t bad_lines = 0;
  if (!session.read_events(events, bad_lines).ok()) {
    summary.counts = nullptr;
    return summary;
  }
  for (const json& e : events) {
    const std::string kind = string_or(e, "kind", "?");
    summary.counts[kind] = summary.counts.value(kind, 0) + 1;
    if (ends_therapy(kind) && summary.end_reason.is_null())
      summary.end_reason = {{"kind", kind},
                            {"t_s", e.value("t", json(nullptr))},
                            {"message", string_or(e, "message", "")}};
  }
  return summary;
}

constexpr std::string_view kEq31Note =
    "eq. 31 is the paper's instantaneous squared norm of the 46-dimensional error state, "
    "sum over the 23 joints of delta_a^2 + delta_b^2: neither a mean nor averaged over time, and "
    "it adds deg^2 (position) to (deg/s)^2 (velocity). The RMS and max errors in degrees are the "
    "standard figures beside it.";

}  // namespace

json report_json(const Session& session, const Metrics& metrics) {
  const Manifest& m = session.manifest();
  json report{
      {key::schema_version, kReportSchemaVersion},
      {key::session, session.folder().string()},
      {key::patient, m.patient_id},
      {key::therapy, m.therapy},
      {key::script, m.script_path},
      {key::script_sha256, m.script_sha256},
      {key::plant, {{"kind", m.plant_kind}, {"model", m.plant_model}}},
      {key::controller, m.controller},
      {key::seed, m.seed ? json(*m.seed) : json(nullptr)},
      {key::start_utc, m.start_utc},
      {key::end_utc, m.end_utc ? json(*m.end_utc) : json(nullptr)},
      {key::outcome, outcome_name(m.outcome)},
      {key::writer_alive, session.writer_alive()},
      {key::ticks, m.counts.ticks},
      {key::overruns, m.counts.overruns},
      {key::dropped_records, m.counts.dropped_records},
      {key::dropped_events, m.counts.dropped_events},
      {key::summary, m.summary},
      {key::notes, json::array({kEq31Note})},
  };
  if (m.interrupted) report[key::interrupted] = to_json(*m.interrupted);
  EventSummary events = summarize_events(session);
  report[key::event_counts] = std::move(events.counts);
  report[key::end_reason] = std::move(events.end_reason);
  report.update(metrics_json(metrics));
  return report;
}

std::string report_text(const Session& session, const Metrics& x) {
  const Manifest& m = session.manifest();
  std::string out;
  const auto line = [&out](std::string text) { out += text + "\n"; };
  const auto or_dash = [](const std::string& s) { return s.empty() ? std::string{"-"} : s; };

  line(fmt::format("Session   {}", session.folder().string()));
  line(fmt::format("Therapy   {} ({}, sha256 {:.12})", m.therapy, or_dash(m.script_path),
                   or_dash(m.script_sha256)));
  line(fmt::format("Patient   {}", or_dash(m.patient_id)));
  line(fmt::format("Plant     {} {}   controller {}   seed {}", or_dash(m.plant_kind),
                   or_dash(m.plant_model), or_dash(m.controller),
                   m.seed ? std::to_string(*m.seed) : "-"));
  line(fmt::format("Start     {}   end {}{}", m.start_utc, m.end_utc.value_or("-"),
                   m.end_utc_estimated ? " (estimated: last write)" : ""));
  std::string outcome{outcome_name(m.outcome)};
  if (session.writer_alive()) outcome += " (still being recorded)";
  if (m.interrupted)
    outcome += fmt::format(" (found {}, {} ticks recovered)", m.interrupted->found_utc,
                           m.interrupted->ticks_recovered);
  line(fmt::format("Outcome   {}", outcome));
  if (const EventSummary events = summarize_events(session); !events.end_reason.is_null())
    line(fmt::format(
        "          {} at t = {:.2f} s: {}", events.end_reason["kind"].get<std::string>(),
        events.end_reason["t_s"].is_number() ? events.end_reason["t_s"].get<double>() : 0.0,
        events.end_reason["message"].get<std::string>()));
  line(fmt::format("Recorded  {:.2f} s, {} samples, {} overruns, {} dropped records", x.duration_s,
                   x.samples, m.counts.overruns, m.counts.dropped_records));
  line("");
  line(fmt::format("Tracking, settled window (t >= {:g} s in mode run, {} samples)",
                   x.options.settle_s, x.settled_samples));
  line(fmt::format("  RMS error            {}", num(x.rms_error_deg, 3, "deg")));
  line(fmt::format("  max |error|          {}{}", num(x.max_abs_error_deg, 3, "deg"),
                   x.max_abs_error_joint
                       ? fmt::format("  ({} at t = {:.2f} s)", *x.max_abs_error_joint,
                                     x.max_abs_error_t_s.value_or(0.0))
                       : std::string{}));
  line(fmt::format("  RMS velocity error   {}", num(x.rms_velocity_error_deg_s, 3, "deg/s")));
  line(fmt::format("  band {:g} deg reached {}", x.options.band_deg,
                   x.convergence_time_s ? fmt::format("at t = {:.2f} s (held {:g} s)",
                                                      *x.convergence_time_s, x.options.band_dwell_s)
                                        : std::string{"never"}));
  if (x.band_share_settled)
    line(fmt::format("  inside the band      {:.1f} % of the settled window",
                     100.0 * *x.band_share_settled));
  line(fmt::format("  max error norm       {}   (sqrt of the sum over joints of delta_a^2)",
                   num(x.error_norm_max_settled_deg, 3, "deg")));
  line(fmt::format("  eq. 31 max (settled) {}{}   final {}", num(x.mse_eq31_max_settled, 4),
                   x.mse_eq31_max_settled_t_s
                       ? fmt::format(" at t = {:.2f} s", *x.mse_eq31_max_settled_t_s)
                       : std::string{},
                   num(x.mse_eq31_final, 4)));
  line("    (eq. 31 sums deg^2 and (deg/s)^2: an instantaneous squared norm, not a mean)");
  if (x.velocity_estimate_rms_deg_s)
    line(fmt::format("  velocity estimate vs truth: RMS {}, max {}",
                     num(x.velocity_estimate_rms_deg_s, 3, "deg/s"),
                     num(x.velocity_estimate_max_deg_s, 3, "deg/s")));
  if (x.true_max_abs_error_deg)
    line(fmt::format("  true error (truth - reference): RMS {}, max {} ({})",
                     num(x.true_rms_error_deg, 3, "deg"), num(x.true_max_abs_error_deg, 3, "deg"),
                     x.true_max_abs_error_joint.value_or("?")));
  if (x.term_shares) {
    std::string shares;
    for (const ControlTermInfo& t : kControlTerms)
      shares += fmt::format("{}{} {:.1f} %", shares.empty() ? "" : ", ", t.name,
                            100.0 * (*x.term_shares)[static_cast<std::size_t>(t.value)]);
    line(fmt::format("  share of the command (mean |duty|, settled): {}", shares));
  }
  line("");
  line(
      "  joint       RMS deg   max deg   RMS vel deg/s  max est-true deg/s  hold p-p deg  "
      "true p-p");
  for (const JointMetrics& j : x.joints)
    line(fmt::format("  {:<10} {:>8}  {:>8}  {:>13}  {:>18}  {:>12}  {:>8}", j.name,
                     num(j.rms_error_deg, 3), num(j.max_abs_error_deg, 3),
                     num(j.rms_velocity_error_deg_s, 3), num(j.velocity_estimate_max_deg_s, 3),
                     num(j.hold_peak_to_peak_deg, 3), num(j.hold_true_peak_to_peak_deg, 3)));
  line("");
  if (x.holds.empty()) {
    line("Holds     none long enough to measure chattering");
  } else {
    line(fmt::format("Holds     chattering after the first {:g} s of each hold",
                     x.options.hold_skip_s));
    for (const HoldMetrics& h : x.holds) {
      line(
          fmt::format("  segment {:>3}  {:7.2f}-{:7.2f} s  max p-p {:.3f} deg ({})  "
                      "norm p-p {:.3f} deg, amplitude {:.3f} deg",
                      h.segment, h.start_s, h.end_s, h.max_peak_to_peak_deg, h.worst_joint,
                      h.norm_peak_to_peak_deg, h.norm_amplitude_deg));
      if (h.true_max_peak_to_peak_deg)
        line(fmt::format(
            "  {:>30}  true max p-p {:.3f} deg ({})  norm p-p {:.3f} deg, "
            "amplitude {:.3f} deg",
            "", *h.true_max_peak_to_peak_deg, h.true_worst_joint,
            h.true_norm_peak_to_peak_deg.value_or(0.0), h.true_norm_amplitude_deg.value_or(0.0)));
    }
    line(fmt::format("  largest      max p-p {}, norm amplitude {}",
                     num(x.hold_peak_to_peak_max_deg, 3, "deg"),
                     num(x.hold_norm_amplitude_max_deg, 3, "deg")));
    if (x.hold_true_peak_to_peak_max_deg) {
      line(fmt::format("  on the truth max p-p {}, norm amplitude {}",
                       num(x.hold_true_peak_to_peak_max_deg, 3, "deg"),
                       num(x.hold_true_norm_amplitude_max_deg, 3, "deg")));
      line(
          "    (measured: floored by the potentiometers' ADC steps; true: what the control law "
          "leaves)");
    }
  }
  if (x.pauses) {
    line("");
    line(*x.pauses == 0
             ? std::string{"Pauses    none"}
             : fmt::format("Pauses    {}, {:.2f} s in all (the operator's pauses and force holds)",
                           *x.pauses, x.paused_s.value_or(0.0)));
  }
  std::string pads, true_pads, interaction;
  bool any_true = false;
  for (std::size_t p = 0; p < kPadCount; ++p) {
    pads += fmt::format(" {:>7}", num(x.max_pad_force_N[p], 1));
    interaction += fmt::format(" {:>7}", num(x.max_interaction_force_N[p], 1));
    true_pads += fmt::format(" {:>7}", num(x.max_true_pad_force_N[p], 1));
    any_true = any_true || x.max_true_pad_force_N[p].has_value();
  }
  line("");
  line("Pads      max |force| N, pads 1-6 (shoulders L R, abdomen L R, hips L R)");
  line(fmt::format("  measured{}", pads));
  line(fmt::format("  tared   {}", interaction));
  if (any_true) line(fmt::format("  true    {}", true_pads));
  if (!x.trunk_vs_plan.empty()) {
    line("");
    line("Trunk     the patient's real posture against the planned one (settled window)");
    for (const AxisMetrics& a : x.trunk_vs_plan)
      line(fmt::format("  {:<13} RMS {}  max {}", a.axis, num(a.rms_deg, 3, "deg"),
                       num(a.max_abs_deg, 3, "deg")));
  }
  return out;
}

}  // namespace dorsa::sessions
