#include "app/session_sink.hpp"

#include <array>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "engine/identification/telemetry_feed.hpp"

namespace dorsa::app {
namespace {

/// Appends to a fixed buffer, cut at its end: formatting on the control thread allocates nothing.
template <class... Args>
void append(std::span<char> to, std::size_t& at, fmt::format_string<Args...> format,
            Args&&... args) {
  if (at >= to.size()) return;
  const auto r =
      fmt::format_to_n(to.data() + at, to.size() - at, format, std::forward<Args>(args)...);
  at = std::min(to.size(), at + r.size);
}

double identified(const engine::TrunkImpedanceEstimator* estimator, sessions::StandardColumn group,
                  std::size_t e) {
  if (estimator == nullptr) return std::numeric_limits<double>::quiet_NaN();
  const engine::AxisImpedance& axis = estimator->axes()[e];
  switch (group) {
    case sessions::StandardColumn::posture_deg:
      return axis.posture_deg;
    case sessions::StandardColumn::stiffness_N_m_per_deg:
      return axis.stiffness_N_m_per_deg;
    default:
      return axis.damping_N_m_s_per_deg;
  }
}

/// The event's reason for an axis without a figure, in the clinician's words.
std::string_view reason_words(const engine::AxisImpedance& axis, std::span<char> buffer,
                              const engine::IdentificationSettings& settings,
                              std::string_view name) {
  std::size_t n = 0;
  if (axis.state == engine::AxisIdentification::not_excited) {
    append(buffer, n, "not excited: {} spanned {:.1f} deg, under the {:.1f} deg it needs", name,
           axis.excursion_deg(), settings.min_excursion_deg);
    return {buffer.data(), n};
  }
  append(buffer, n,
         "not observed: over {:.1f} deg of {} the pad sensors showed {:.2f} N·m of "
         "resistance, under {:.2f} (force they cannot see, e.g. shear on normal-only cells)",
         axis.excursion_deg(), name, axis.fitted_N_m_per_deg * axis.excursion_deg(),
         settings.min_resistance_N_m);
  return {buffer.data(), n};
}

/// The value of element `e` of a standard column group in a tick. The switch has no default: a
/// group added to sessions::kStandardColumns without its value here is a compiler warning
/// (-Wswitch), an error in CI.
double tick_value(const engine::TickTelemetry& tick, sessions::StandardColumn group,
                  std::size_t e) {
  using C = sessions::StandardColumn;
  switch (group) {
    case C::t_s:
      return tick.t_s;
    case C::segment:
      return tick.segment;
    case C::mode:
      return static_cast<double>(tick.mode);
    case C::hold:
      return tick.hold ? 1.0 : 0.0;
    case C::ref_deg:
      return tick.reference_deg[e];
    case C::ref_vel_deg_s:
      return tick.reference_velocity_deg_s[e];
    case C::meas_deg:
      return tick.measured_deg[e];
    case C::vel_est_deg_s:
      return tick.velocity_estimate_deg_s[e];
    case C::duty:
      return tick.duty[e];
    case C::pad_N:
      return tick.pad_force_N[e];
    case C::pad_shear_x_N:
      return tick.pad_shear_x_N[e];
    case C::pad_shear_y_N:
      return tick.pad_shear_y_N[e];
    case C::plan_deg:
      return tick.planned[kTrunkAxes[e]];
    case C::term_duty:
      return tick.term_duty[e];
    case C::yield_deg:
      return tick.yield[kTrunkAxes[e]];
    case C::true_deg:
      return tick.truth.angle_deg[e];
    case C::true_vel_deg_s:
      return tick.truth.velocity_deg_s[e];
    case C::true_pad_N:
      return tick.truth.pad_force_N[e];
    case C::trunk_deg:
      return tick.truth.trunk[kTrunkAxes[e]];
    case C::posture_deg:
    case C::stiffness_N_m_per_deg:
    case C::damping_N_m_s_per_deg:
      break;  // the estimator's, not the tick's (SessionSink::record)
  }
  return 0.0;
}

}  // namespace

SessionSink::SessionSink(sessions::SessionRecorder& recorder,
                         engine::TrunkImpedanceEstimator* identification)
    : recorder_(recorder), identification_(identification), record_(recorder.make_record()) {
  const sessions::StandardColumnIds ids = sessions::StandardColumnIds::resolve(recorder.schema());
  for (const sessions::StandardColumnInfo& group : sessions::kStandardColumns) {
    const auto slots = ids.of(group.value);
    for (std::size_t e = 0; e < slots.size(); ++e)
      if (slots[e]) columns_.push_back({*slots[e], group.value, e, group.source});
  }
}

void SessionSink::record(const engine::TickTelemetry& tick) noexcept {
  if (identification_ != nullptr) identification_->update(engine::identification_sample(tick));
  using C = sessions::StandardColumn;
  for (const Filled& c : columns_) {
    if (c.group == C::posture_deg || c.group == C::stiffness_N_m_per_deg ||
        c.group == C::damping_N_m_s_per_deg)
      record_.set(c.column, identified(identification_, c.group, c.element));
    else if (recorded(c.source,
                      {.simulation_truth = tick.has_truth, .shear_cells = tick.pad_shear_sensed}))
      record_.set(c.column, tick_value(tick, c.group, c.element));
  }
  recorder_.push(record_);  // a full ring drops the record; the recorder counts and logs it
  if (identification_ != nullptr) {
    bool newly = false;
    for (bool n : identification_->newly_identified())
      newly = newly || n;
    const bool cut = was_valid_ && !tick.patient_valid;
    const bool due =
        last_identified_s_ >= 0.0 && tick.t_s - last_identified_s_ >= kIdentifiedEvery_s;
    if (newly || cut || due) log_identified(tick.t_s);
    was_valid_ = tick.patient_valid;
  }
}

void SessionSink::log_identified(double t_s) noexcept {
  // Formatted into fixed buffers: the control thread allocates nothing.
  std::array<char, 1000> details{};
  std::array<char, 240> message{};
  std::array<std::array<char, 200>, kTrunkAxisCount> reasons{};
  const engine::IdentificationSettings& settings = identification_->settings();
  std::size_t d = 0, m = 0;
  append(details, d, "{{");
  for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
    const engine::AxisImpedance& axis = identification_->axes()[a];
    const std::string_view name = axis_name(kTrunkAxes[a]);
    if (axis.state == engine::AxisIdentification::identified) {
      append(details, d, "{}\"{}\": {:.4f}", a ? ", " : "", name, axis.stiffness_N_m_per_deg);
      append(message, m, "{}{} {:.3f} N·m/deg", a ? ", " : "", name, axis.stiffness_N_m_per_deg);
    } else {
      append(details, d, "{}\"{}\": null", a ? ", " : "", name);
      append(message, m, "{}{} none", a ? ", " : "", name);
    }
  }
  append(details, d, ", \"unit\": \"N·m/deg\", \"reasons\": {{");
  bool first = true;
  for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
    const engine::AxisImpedance& axis = identification_->axes()[a];
    if (axis.state == engine::AxisIdentification::identified) continue;
    const std::string_view name = axis_name(kTrunkAxes[a]);
    append(details, d, "{}\"{}\": \"{}\"", first ? "" : ", ", name,
           reason_words(axis, reasons[a], settings, name));
    first = false;
  }
  append(details, d, "}}, \"damping_N_m_s_per_deg\": {{");
  for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
    const double c = identification_->axes()[a].damping_N_m_s_per_deg;
    if (std::isnan(c))
      append(details, d, "{}\"{}\": null", a ? ", " : "", axis_name(kTrunkAxes[a]));
    else
      append(details, d, "{}\"{}\": {:.4f}", a ? ", " : "", axis_name(kTrunkAxes[a]), c);
  }
  append(details, d, "}}}}");
  recorder_.event(t_s, event_name(EventKind::stiffness_identified),
                  std::string_view(message.data(), m), std::string_view(details.data(), d));
  last_identified_s_ = t_s;
}

void SessionSink::event(double t_s, engine::LoopEventKind kind, std::string_view message) noexcept {
  recorder_.event(t_s, event_name(kind), message);
}

void SessionSink::event_with_details(double t_s, engine::LoopEventKind kind,
                                     std::string_view message,
                                     std::string_view details_json) noexcept {
  recorder_.event(t_s, event_name(kind), message, details_json);
}

}  // namespace dorsa::app
