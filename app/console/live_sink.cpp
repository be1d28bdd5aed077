#include "app/console/live_sink.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace dorsa::app::console {

TickErrors tick_errors(const engine::TickTelemetry& tick) {
  TickErrors e;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const double delta_a = tick.measured_deg[j] - tick.reference_deg[j];
    const double delta_b = tick.velocity_estimate_deg_s[j] - tick.reference_velocity_deg_s[j];
    e.eq31 += delta_a * delta_a + delta_b * delta_b;  // eq. 31, deg² + (deg/s)² (ERRATA)
    if (std::abs(delta_a) > e.max_error_deg || e.max_error_joint < 0) {
      e.max_error_deg = std::abs(delta_a);
      e.max_error_joint = static_cast<std::int32_t>(j);
    }
  }
  return e;
}

void LiveSink::record(const engine::TickTelemetry& tick) noexcept {
  last_t_s_.store(tick.t_s, std::memory_order_release);
  const TickErrors errors = tick_errors(tick);
  double pad_max = 0.0;
  for (const double f : tick.pad_force_N)
    pad_max = std::max(pad_max, std::abs(f));

  // A bucket covers [k·0.1 s, (k+1)·0.1 s) of session time; it closes on the first later tick.
  const double bucket_start =
      std::floor(tick.t_s / LiveFrame::kBucket_s + 1e-9) * LiveFrame::kBucket_s;
  if (open_started_ && bucket_start > open_.t_s + 0.5 * LiveFrame::kBucket_s) {
    recent_[buckets_ % LiveFrame::kRecentBuckets] = open_;
    ++buckets_;
    open_started_ = false;
  }
  if (!open_started_) {
    open_ = PeakBucket{bucket_start, 0.0, 0.0, 0.0};
    open_started_ = true;
  }
  open_.eq31_max = std::max(open_.eq31_max, errors.eq31);
  open_.error_max_deg = std::max(open_.error_max_deg, errors.max_error_deg);
  open_.pad_max_N = std::max(open_.pad_max_N, pad_max);

  LiveFrame& frame = frames_.back();
  frame.ticks = ++ticks_;
  frame.tick = tick;
  frame.eq31 = errors.eq31;
  frame.max_error_deg = errors.max_error_deg;
  frame.max_error_joint = errors.max_error_joint;
  frame.buckets = buckets_;
  frame.recent = recent_;
  frames_.publish();
}

void LiveSink::event(double t_s, engine::LoopEventKind kind, std::string_view message) noexcept {
  LiveEvent e;
  e.t_s = t_s;
  e.kind = kind;
  const std::size_t n = std::min(message.size(), e.text.size() - 1);
  std::memcpy(e.text.data(), message.data(), n);
  e.text[n] = '\0';
  if (!events_.push(e)) dropped_events_.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace dorsa::app::console
