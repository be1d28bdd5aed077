#include "engine/loop/pacer.hpp"

#include <algorithm>
#include <cerrno>

namespace dorsa::engine {
namespace {

double seconds_since(const timespec& origin) {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<double>(now.tv_sec - origin.tv_sec) +
         1e-9 * static_cast<double>(now.tv_nsec - origin.tv_nsec);
}

timespec plus(const timespec& origin, double seconds) {
  const auto ns = static_cast<std::int64_t>(seconds * 1e9);
  timespec t = origin;
  t.tv_sec += static_cast<time_t>(ns / 1'000'000'000);
  t.tv_nsec += static_cast<long>(ns % 1'000'000'000);
  if (t.tv_nsec >= 1'000'000'000) t.tv_sec += 1, t.tv_nsec -= 1'000'000'000;
  return t;
}

}  // namespace

Pacer::Pacer(double period_s, bool realtime) : period_s_(period_s), realtime_(realtime) {}

void Pacer::start() {
  clock_gettime(CLOCK_MONOTONIC, &origin_);
  tick_ = 0;
  jitter_sum_s_ = 0.0;
  statistics_ = {};
  jitter_histogram_.fill(0);
}

void Pacer::wait_for_next_tick() {
  const double deadline_s = static_cast<double>(tick_) * period_s_;
  if (realtime_) {
    const timespec deadline = plus(origin_, deadline_s);
    // EINTR (a signal) only wakes us early: go back to sleep until the same absolute deadline.
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
    }
  }
  wake_s_ = seconds_since(origin_);
  const double jitter = realtime_ ? std::max(0.0, wake_s_ - deadline_s) : 0.0;
  jitter_sum_s_ += jitter;
  if (realtime_)
    ++jitter_histogram_[std::min(jitter_histogram_.size() - 1,
                                 static_cast<std::size_t>(jitter / kBin_s))];
  statistics_.max_jitter_s = std::max(statistics_.max_jitter_s, jitter);
  ++tick_;
  statistics_.ticks = tick_;
  statistics_.mean_jitter_s = jitter_sum_s_ / static_cast<double>(tick_);
}

PaceStatistics Pacer::summary() const {
  PaceStatistics s = statistics_;
  std::uint64_t total = 0;
  for (const std::uint32_t n : jitter_histogram_)
    total += n;
  if (total == 0) return s;
  const auto percentile = [&](double q) {
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(total - 1));
    std::uint64_t seen = 0;
    for (std::size_t bin = 0; bin < jitter_histogram_.size(); ++bin) {
      seen += jitter_histogram_[bin];
      if (seen > rank)  // the bin's upper edge: a conservative figure
        return std::min(static_cast<double>(bin + 1) * kBin_s, s.max_jitter_s);
    }
    return s.max_jitter_s;
  };
  s.p50_jitter_s = percentile(0.50);
  s.p99_jitter_s = percentile(0.99);
  return s;
}

void Pacer::end_of_work() {
  const double now = seconds_since(origin_);
  statistics_.last_work_s = now - wake_s_;
  statistics_.max_work_s = std::max(statistics_.max_work_s, statistics_.last_work_s);
  if (realtime_ && now > static_cast<double>(tick_) * period_s_) ++statistics_.overruns;
}

}  // namespace dorsa::engine
