// The keys of `dorsa report --json` (docs/sessions.md, "Report"), spelled once: the report, the
// metrics and the manifest's compact figures are built from these names, and scripts/results.py
// reads them (tests/sessions/report_keys_test.cpp runs it on a real report).
#pragma once

#include <array>
#include <string_view>

namespace dorsa::sessions {

/// Raise it when a key is renamed or removed, or its meaning changes (adding a key does not):
/// readers such as scripts/results.py refuse a report of a version they do not know.
inline constexpr int kReportSchemaVersion = 1;

namespace key {
inline constexpr std::string_view schema_version = "schema_version";
inline constexpr std::string_view session = "session";
inline constexpr std::string_view patient = "patient";
inline constexpr std::string_view therapy = "therapy";
inline constexpr std::string_view script = "script";
inline constexpr std::string_view script_sha256 = "script_sha256";
inline constexpr std::string_view plant = "plant";
inline constexpr std::string_view controller = "controller";
inline constexpr std::string_view seed = "seed";
inline constexpr std::string_view start_utc = "start_utc";
inline constexpr std::string_view end_utc = "end_utc";
inline constexpr std::string_view outcome = "outcome";
inline constexpr std::string_view writer_alive = "writer_alive";
inline constexpr std::string_view ticks = "ticks";
inline constexpr std::string_view overruns = "overruns";
inline constexpr std::string_view dropped_records = "dropped_records";
inline constexpr std::string_view dropped_events = "dropped_events";
inline constexpr std::string_view summary = "summary";
inline constexpr std::string_view notes = "notes";
inline constexpr std::string_view interrupted = "interrupted";
inline constexpr std::string_view event_counts = "event_counts";
inline constexpr std::string_view end_reason = "end_reason";
inline constexpr std::string_view patient_name = "patient_name";  ///< the registry's; null if none
inline constexpr std::string_view clinical = "clinical";          ///< kClinicalKeys
// The clinical figures (sessions/clinical.hpp), the report's `clinical` object; the range part
// is also the manifest's `clinical`, which `dorsa progress` reads.
inline constexpr std::string_view range_of_motion = "range_of_motion";
inline constexpr std::string_view trunk_recorded = "trunk_recorded";
inline constexpr std::string_view reached_by = "reached_by";  ///< "trunk", "orthosis" or null
inline constexpr std::string_view max_force_N = "max_force_N";
inline constexpr std::string_view plan_known = "plan_known";
inline constexpr std::string_view plan_problem = "plan_problem";
inline constexpr std::string_view movements = "movements";
inline constexpr std::string_view planned_segments = "planned_segments";
inline constexpr std::string_view reached_segments = "reached_segments";
inline constexpr std::string_view force_limit_N = "force_limit_N";
inline constexpr std::string_view force_holds = "force_holds";
inline constexpr std::string_view force_hold_s = "force_hold_s";
inline constexpr std::string_view abandoned_movements = "abandoned_movements";
inline constexpr std::string_view identified_stiffness = "identified_stiffness";
inline constexpr std::string_view events = "events";
// The metrics of the telemetry (sessions/metrics.hpp), merged into the report.
inline constexpr std::string_view settle_s = "settle_s";
inline constexpr std::string_view band_deg = "band_deg";
inline constexpr std::string_view band_dwell_s = "band_dwell_s";
inline constexpr std::string_view hold_skip_s = "hold_skip_s";
inline constexpr std::string_view control_period_s = "control_period_s";
inline constexpr std::string_view samples = "samples";
inline constexpr std::string_view settled_samples = "settled_samples";
inline constexpr std::string_view first_t_s = "first_t_s";
inline constexpr std::string_view last_t_s = "last_t_s";
inline constexpr std::string_view duration_s = "duration_s";
inline constexpr std::string_view mse_eq31_max_settled = "mse_eq31_max_settled";
inline constexpr std::string_view mse_eq31_max_settled_t_s = "mse_eq31_max_settled_t_s";
inline constexpr std::string_view mse_eq31_max = "mse_eq31_max";
inline constexpr std::string_view mse_eq31_final = "mse_eq31_final";
inline constexpr std::string_view rms_error_deg = "rms_error_deg";
inline constexpr std::string_view max_abs_error_deg = "max_abs_error_deg";
inline constexpr std::string_view max_abs_error_joint = "max_abs_error_joint";
inline constexpr std::string_view max_abs_error_t_s = "max_abs_error_t_s";
inline constexpr std::string_view rms_velocity_error_deg_s = "rms_velocity_error_deg_s";
inline constexpr std::string_view max_abs_velocity_error_deg_s = "max_abs_velocity_error_deg_s";
inline constexpr std::string_view convergence_time_s = "convergence_time_s";
inline constexpr std::string_view band_share_settled = "band_share_settled";
inline constexpr std::string_view error_norm_max_settled_deg = "error_norm_max_settled_deg";
inline constexpr std::string_view velocity_estimate_rms_deg_s = "velocity_estimate_rms_deg_s";
inline constexpr std::string_view velocity_estimate_max_deg_s = "velocity_estimate_max_deg_s";
inline constexpr std::string_view true_rms_error_deg = "true_rms_error_deg";
inline constexpr std::string_view true_max_abs_error_deg = "true_max_abs_error_deg";
inline constexpr std::string_view true_max_abs_error_joint = "true_max_abs_error_joint";
inline constexpr std::string_view term_shares = "term_shares";
inline constexpr std::string_view joints = "joints";
inline constexpr std::string_view max_pad_force_N = "max_pad_force_N";
inline constexpr std::string_view max_true_pad_force_N = "max_true_pad_force_N";
inline constexpr std::string_view max_interaction_force_N = "max_interaction_force_N";
inline constexpr std::string_view holds = "holds";
inline constexpr std::string_view hold_peak_to_peak_max_deg = "hold_peak_to_peak_max_deg";
inline constexpr std::string_view hold_norm_amplitude_max_deg = "hold_norm_amplitude_max_deg";
inline constexpr std::string_view hold_true_peak_to_peak_max_deg = "hold_true_peak_to_peak_max_deg";
inline constexpr std::string_view hold_true_norm_amplitude_max_deg =
    "hold_true_norm_amplitude_max_deg";
inline constexpr std::string_view pauses = "pauses";
inline constexpr std::string_view paused_s = "paused_s";
inline constexpr std::string_view trunk_vs_plan = "trunk_vs_plan";
}  // namespace key

/// Add a new report key above and here. A report has exactly these keys and kMetricKeys
/// (`interrupted` only for a session found dead).
inline constexpr std::array kReportKeys{
    key::schema_version,
    key::session,
    key::patient,
    key::therapy,
    key::script,
    key::script_sha256,
    key::plant,
    key::controller,
    key::seed,
    key::start_utc,
    key::end_utc,
    key::outcome,
    key::writer_alive,
    key::ticks,
    key::overruns,
    key::dropped_records,
    key::dropped_events,
    key::summary,
    key::notes,
    key::interrupted,
    key::event_counts,
    key::end_reason,
    key::patient_name,
    key::clinical,
    key::identified_stiffness,
};

/// Keys of the range figures (range_json): the manifest's `clinical`, and part of the report's.
inline constexpr std::array kRangeKeys{key::range_of_motion, key::trunk_recorded, key::reached_by,
                                       key::max_pad_force_N, key::max_force_N};

/// Keys of the report's `clinical` object (clinical_json); `plan_problem` only when the plan is
/// not known. Add a new clinical figure here.
inline constexpr std::array kClinicalKeys{
    key::range_of_motion,  key::trunk_recorded,      key::reached_by,    key::max_pad_force_N,
    key::max_force_N,      key::plan_known,          key::plan_problem,  key::movements,
    key::planned_segments, key::reached_segments,    key::force_limit_N, key::force_holds,
    key::force_hold_s,     key::abandoned_movements, key::events,
};

/// Keys of metrics_json(), also in every report; add a new metric here.
inline constexpr std::array kMetricKeys{
    key::settle_s,
    key::band_deg,
    key::band_dwell_s,
    key::hold_skip_s,
    key::control_period_s,
    key::samples,
    key::settled_samples,
    key::first_t_s,
    key::last_t_s,
    key::duration_s,
    key::mse_eq31_max_settled,
    key::mse_eq31_max_settled_t_s,
    key::mse_eq31_max,
    key::mse_eq31_final,
    key::rms_error_deg,
    key::max_abs_error_deg,
    key::max_abs_error_joint,
    key::max_abs_error_t_s,
    key::rms_velocity_error_deg_s,
    key::max_abs_velocity_error_deg_s,
    key::convergence_time_s,
    key::band_share_settled,
    key::error_norm_max_settled_deg,
    key::velocity_estimate_rms_deg_s,
    key::velocity_estimate_max_deg_s,
    key::true_rms_error_deg,
    key::true_max_abs_error_deg,
    key::true_max_abs_error_joint,
    key::term_shares,
    key::joints,
    key::max_pad_force_N,
    key::max_true_pad_force_N,
    key::max_interaction_force_N,
    key::holds,
    key::hold_peak_to_peak_max_deg,
    key::hold_norm_amplitude_max_deg,
    key::hold_true_peak_to_peak_max_deg,
    key::hold_true_norm_amplitude_max_deg,
    key::pauses,
    key::paused_s,
    key::trunk_vs_plan,
};

/// The figures a listing needs, kept in a finished manifest's "metrics" (a subset of kMetricKeys).
inline constexpr std::array kCompactMetricKeys{
    key::settle_s,
    key::samples,
    key::duration_s,
    key::rms_error_deg,
    key::max_abs_error_deg,
    key::convergence_time_s,
    key::mse_eq31_max_settled,
};

template <std::size_t N, std::size_t M>
constexpr bool keys_within(const std::array<std::string_view, N>& some,
                           const std::array<std::string_view, M>& all) {
  for (std::string_view k : some) {
    bool found = false;
    for (std::string_view a : all)
      found = found || a == k;
    if (!found) return false;
  }
  return true;
}
template <std::size_t N>
constexpr bool keys_distinct(const std::array<std::string_view, N>& keys) {
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (keys[i] == keys[k]) return false;
  return true;
}
static_assert(keys_within(kCompactMetricKeys, kMetricKeys), "compact metrics are metrics");
static_assert(keys_within(kRangeKeys, kClinicalKeys), "the range figures are clinical figures");
template <std::size_t N, std::size_t M>
constexpr bool keys_disjoint(const std::array<std::string_view, N>& a,
                             const std::array<std::string_view, M>& b) {
  for (std::string_view x : a)
    for (std::string_view y : b)
      if (x == y) return false;
  return true;
}
static_assert(keys_distinct(kReportKeys) && keys_distinct(kMetricKeys) &&
              keys_distinct(kClinicalKeys));
static_assert(keys_disjoint(kReportKeys, kMetricKeys), "a metric must not hide a report key");

}  // namespace dorsa::sessions
