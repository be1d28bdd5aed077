#include "app/session_sink.hpp"

namespace dorsa::app {
namespace {

void set(sessions::Record& record, const sessions::StandardColumnIds::Id& id, double value) {
  if (id) record.set(*id, value);
}

}  // namespace

SessionSink::SessionSink(sessions::SessionRecorder& recorder)
    : recorder_(recorder),
      ids_(sessions::StandardColumnIds::resolve(recorder.schema())),
      record_(recorder.make_record()) {}

void SessionSink::record(const engine::TickTelemetry& tick) noexcept {
  set(record_, ids_.t_s, tick.t_s);
  set(record_, ids_.segment, tick.segment);
  set(record_, ids_.mode, static_cast<double>(tick.mode));
  set(record_, ids_.hold, tick.hold ? 1.0 : 0.0);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    set(record_, ids_.ref_deg[j], tick.reference_deg[j]);
    set(record_, ids_.ref_vel_deg_s[j], tick.reference_velocity_deg_s[j]);
    set(record_, ids_.meas_deg[j], tick.measured_deg[j]);
    set(record_, ids_.vel_est_deg_s[j], tick.velocity_estimate_deg_s[j]);
    set(record_, ids_.duty[j], tick.duty[j]);
    if (tick.has_truth) {
      set(record_, ids_.true_deg[j], tick.truth.angle_deg[j]);
      set(record_, ids_.true_vel_deg_s[j], tick.truth.velocity_deg_s[j]);
    }
  }
  for (std::size_t p = 0; p < kPadCount; ++p) {
    set(record_, ids_.pad_N[p], tick.pad_force_N[p]);
    if (tick.has_truth) set(record_, ids_.true_pad_N[p], tick.truth.pad_force_N[p]);
  }
  for (const TrunkAxis axis : kTrunkAxes) {
    const auto a = static_cast<std::size_t>(axis);
    set(record_, ids_.plan_deg[a], tick.planned[axis]);
    if (tick.has_truth) set(record_, ids_.trunk_deg[a], tick.truth.trunk[axis]);
  }
  for (std::size_t k = 0; k < tick.term_duty.size(); ++k)
    set(record_, ids_.term_duty[k], tick.term_duty[k]);
  recorder_.push(record_);  // a full ring drops the record; the recorder counts and logs it
}

void SessionSink::event(double t_s, engine::LoopEventKind kind, std::string_view message) noexcept {
  recorder_.event(t_s, engine::event_kind_name(kind), message);
}

}  // namespace dorsa::app
