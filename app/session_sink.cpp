#include "app/session_sink.hpp"

namespace dorsa::app {
namespace {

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
    case C::true_deg:
      return tick.truth.angle_deg[e];
    case C::true_vel_deg_s:
      return tick.truth.velocity_deg_s[e];
    case C::true_pad_N:
      return tick.truth.pad_force_N[e];
    case C::trunk_deg:
      return tick.truth.trunk[kTrunkAxes[e]];
  }
  return 0.0;
}

}  // namespace

SessionSink::SessionSink(sessions::SessionRecorder& recorder)
    : recorder_(recorder), record_(recorder.make_record()) {
  const sessions::StandardColumnIds ids = sessions::StandardColumnIds::resolve(recorder.schema());
  for (const sessions::StandardColumnInfo& group : sessions::kStandardColumns) {
    const auto slots = ids.of(group.value);
    for (std::size_t e = 0; e < slots.size(); ++e)
      if (slots[e]) columns_.push_back({*slots[e], group.value, e, group.source});
  }
}

void SessionSink::record(const engine::TickTelemetry& tick) noexcept {
  for (const Filled& c : columns_)
    if (recorded(c.source,
                 {.simulation_truth = tick.has_truth, .shear_cells = tick.pad_shear_sensed}))
      record_.set(c.column, tick_value(tick, c.group, c.element));
  recorder_.push(record_);  // a full ring drops the record; the recorder counts and logs it
}

void SessionSink::event(double t_s, engine::LoopEventKind kind, std::string_view message) noexcept {
  recorder_.event(t_s, event_name(kind), message);
}

}  // namespace dorsa::app
