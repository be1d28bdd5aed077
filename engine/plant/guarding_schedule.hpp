// When a volunteer guards: a seeded Poisson process of episodes of higher resistance (the
// patient tensing against the movement), drawn lazily as simulated time advances so that the same
// seed always gives the same episodes however the time is stepped.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "engine/plant/body.hpp"

namespace dorsa::engine {

struct GuardingEpisode {
  double start_s = 0.0;
  double duration_s = 0.0;
};

class GuardingSchedule {
 public:
  /// No episodes at all when `settings` is empty or `enabled` is false.
  GuardingSchedule(const std::optional<GuardingSettings>& settings, bool enabled,
                   std::uint64_t seed);

  /// The resistance multiplier at t (t non-decreasing between calls): 1 outside episodes,
  /// the body's factor inside, raised and released along a half cosine over ramp_s.
  double level(double t_s);

  /// Episodes that have started by the last call to level().
  [[nodiscard]] const std::vector<GuardingEpisode>& episodes() const { return started_; }

 private:
  void draw_next();

  std::optional<GuardingSettings> settings_;
  std::mt19937_64 rng_;
  GuardingEpisode next_{};
  std::vector<GuardingEpisode> started_;
};

}  // namespace dorsa::engine
