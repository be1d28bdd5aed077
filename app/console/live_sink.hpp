// What the console sees of a running therapy, published by the control thread without waiting:
// a snapshot of the latest tick (triple buffer) with eq. 31 and the tracking error already
// worked out, the peaks of every 0.1 s so that a screen drawing at 10 frames a second misses none,
// and the loop's events through a bounded lock-free queue.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <boost/lockfree/spsc_queue.hpp>

#include "app/console/triple_buffer.hpp"
#include "engine/loop/telemetry_sink.hpp"

namespace dorsa::app::console {

/// Peaks over one stretch of session time.
struct PeakBucket {
  double t_s = 0.0;            ///< start of the stretch
  double eq31_max = 0.0;       ///< max of eq. 31, deg² + (deg/s)²
  double error_max_deg = 0.0;  ///< max over joints and ticks of |meas − ref|
  double pad_max_N = 0.0;      ///< max over pads and ticks of |F|
};

struct LiveFrame {
  static constexpr std::size_t kRecentBuckets = 64;  ///< 6.4 s: a slow frame still misses none
  static constexpr double kBucket_s = 0.1;

  std::uint64_t ticks = 0;  ///< ticks published so far (0: none yet)
  engine::TickTelemetry tick;
  /// Eq. 31 of this tick: MSE(kT) = Σ_j (δ_a,j² + δ_b,j²), δ_a = meas − ref (deg), δ_b = vel_est
  /// − ref_vel (deg/s), an instantaneous squared norm exactly as the paper defines it (ERRATA).
  double eq31 = 0.0;
  double max_error_deg = 0.0;  ///< max_j |δ_a,j| of this tick
  std::int32_t max_error_joint = -1;
  std::uint64_t buckets = 0;  ///< completed buckets; bucket b is recent[b % kRecentBuckets]
  std::array<PeakBucket, kRecentBuckets> recent{};
};

/// One event of the loop, copied into a fixed slot (the control thread does not allocate).
struct LiveEvent {
  double t_s = 0.0;
  engine::LoopEventKind kind = engine::LoopEventKind::start;
  std::array<char, 160> text{};  ///< NUL-terminated, cut to fit
  std::string_view message() const { return text.data(); }
};

/// Eq. 31 and the largest |δ_a| of one tick.
struct TickErrors {
  double eq31 = 0.0;
  double max_error_deg = 0.0;
  std::int32_t max_error_joint = -1;
};
TickErrors tick_errors(const engine::TickTelemetry& tick);

/// A TelemetrySink (for PreparedRun::run's second sink) that publishes; noexcept and allocation-
/// free on the control thread. The console is its only reader.
class LiveSink final : public engine::TelemetrySink {
 public:
  void record(const engine::TickTelemetry& tick) noexcept override;
  void event(double t_s, engine::LoopEventKind kind, std::string_view message) noexcept override;

  /// Reader: the newest frame (the same one again when no tick came since).
  const LiveFrame& latest() {
    frames_.take();
    return frames_.front();
  }
  /// Reader: the next event not yet taken.
  bool next_event(LiveEvent& out) { return events_.pop(out); }
  /// Any thread: the session time of the latest tick (0 before the first).
  double last_t_s() const { return last_t_s_.load(std::memory_order_acquire); }
  /// Events the queue had no room for (the session's log still has them all).
  std::uint64_t dropped_events() const { return dropped_events_.load(std::memory_order_relaxed); }

 private:
  TripleBuffer<LiveFrame> frames_;
  boost::lockfree::spsc_queue<LiveEvent, boost::lockfree::capacity<256>> events_;
  std::atomic<std::uint64_t> dropped_events_{0};
  std::atomic<double> last_t_s_{0.0};
  static_assert(std::atomic<double>::is_always_lock_free, "the control thread never locks");
  // The writer's running state.
  std::uint64_t ticks_ = 0;
  std::uint64_t buckets_ = 0;
  PeakBucket open_;
  bool open_started_ = false;
  std::array<PeakBucket, LiveFrame::kRecentBuckets> recent_{};
};

}  // namespace dorsa::app::console
