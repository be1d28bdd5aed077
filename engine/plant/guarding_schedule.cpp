#include "engine/plant/guarding_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dorsa::engine {
namespace {

/// Episodes are kept for the record; room for this many is made up front, so that level(),
/// called on the control thread every plant step, does not allocate: each episode lasts at
/// least min_duration_s + 2·ramp_s plus a gap, so 1024 of them outlast any therapy the language
/// allows (2 h) at the volunteers' settings (one a minute on average).
constexpr std::size_t kReservedEpisodes = 1024;

}  // namespace

GuardingSchedule::GuardingSchedule(const std::optional<GuardingSettings>& settings, bool enabled,
                                   std::uint64_t seed)
    : rng_(seed) {
  if (settings && enabled) {
    started_.reserve(kReservedEpisodes);
    settings_ = settings;
    next_.start_s = 0.0;
    next_.duration_s = 0.0;
    draw_next();
  }
}

void GuardingSchedule::draw_next() {
  // Exponential gaps from the end of the previous episode (never overlapping), uniform lengths.
  std::exponential_distribution<double> gap(1.0 / settings_->mean_interval_s);
  std::uniform_real_distribution<double> length(settings_->min_duration_s,
                                                settings_->max_duration_s);
  const double previous_end = next_.start_s + next_.duration_s + 2.0 * settings_->ramp_s;
  next_.start_s = previous_end + gap(rng_);
  next_.duration_s = length(rng_);
}

double GuardingSchedule::level(double t_s) {
  if (!settings_) return 1.0;
  while (t_s >= next_.start_s) {
    started_.push_back(next_);
    draw_next();
  }
  if (started_.empty()) return 1.0;
  const GuardingEpisode& e = started_.back();
  const double ramp = settings_->ramp_s;
  const double rise = ramp > 0.0 ? std::clamp((t_s - e.start_s) / ramp, 0.0, 1.0) : 1.0;
  const double end = e.start_s + e.duration_s;
  const double fall =
      ramp > 0.0 ? std::clamp(1.0 - (t_s - end) / ramp, 0.0, 1.0) : (t_s <= end ? 1.0 : 0.0);
  const double shape = std::min(rise, fall);
  const double smooth = 0.5 - 0.5 * std::cos(std::numbers::pi * shape);
  return 1.0 + (settings_->factor - 1.0) * smooth;
}

}  // namespace dorsa::engine
