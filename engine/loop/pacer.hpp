// The two paces of the control loop: as fast as possible, and real time from an absolute clock.
#pragma once

#include <array>
#include <cstdint>
#include <ctime>

namespace dorsa::engine {

/// What real-time pacing measured: how late each tick woke, and how many overran their period.
struct PaceStatistics {
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;  ///< ticks whose work ended after the next tick's deadline
  double max_jitter_s = 0.0;   ///< latest wake-up after the deadline
  double mean_jitter_s = 0.0;
  double p50_jitter_s = 0.0;  ///< median wake-up lateness (summary() only; 10 µs resolution)
  double p99_jitter_s = 0.0;  ///< 99th percentile (summary() only)
  double max_work_s = 0.0;    ///< longest time from wake-up to the end of a tick's work
  double last_work_s = 0.0;   ///< the latest tick's
};

/// Paces ticks of period T on CLOCK_MONOTONIC with clock_nanosleep(TIMER_ABSTIME): deadlines are
/// absolute (start + k·T), so a late tick does not push the ones after it (no drift).
class Pacer {
 public:
  /// realtime = false: no sleeping (simulation as fast as it runs); the statistics still count.
  Pacer(double period_s, bool realtime);

  /// Call once before the first tick.
  void start();
  /// Sleeps until tick k's deadline (realtime) and records the wake-up's lateness.
  void wait_for_next_tick();
  /// Call when a tick's work is done: counts an overrun if it ended past the next deadline.
  void end_of_work();

  const PaceStatistics& statistics() const { return statistics_; }
  /// The statistics with the jitter's percentiles, from a fixed histogram (no allocation).
  PaceStatistics summary() const;
  bool realtime() const { return realtime_; }

 private:
  double period_s_;
  bool realtime_;
  timespec origin_{};
  std::uint64_t tick_ = 0;
  double wake_s_ = 0.0;
  double jitter_sum_s_ = 0.0;
  PaceStatistics statistics_;
  static constexpr double kBin_s = 10e-6;
  std::array<std::uint32_t, 2001> jitter_histogram_{};  ///< 10 µs bins to 20 ms, then the rest
};

}  // namespace dorsa::engine
