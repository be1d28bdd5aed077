// Therapy time, which can slow to a halt and start again without a jump in the references.
#pragma once

#include <algorithm>
#include <cmath>

namespace dorsa::engine {

/// Plan time advances at a rate r ∈ [0, 1] of real time. A pause takes r smoothly from 1 to 0
/// over ramp_s (smoothstep), a resume back to 1, so the reference velocity θ̇*·r never jumps and
/// the reference acceleration θ̈*·r² + θ̇*·ṙ stays bounded: the patient is never jerked.
class PlanClock {
 public:
  explicit PlanClock(double ramp_s) : ramp_s_(ramp_s) {}

  /// Running: r goes (or stays) toward 1; not running: toward 0.
  void set_running(bool running) { running_ = running; }
  /// The ramp for what follows (a protective stop decelerates faster than a pause); the rate
  /// continues from where it is, so it never jumps.
  void set_ramp_s(double ramp_s) { ramp_s_ = ramp_s; }
  /// Plan time stops at once: only when power is removed (category 0), so nothing follows it.
  void halt_now() {
    running_ = false;
    progress_ = 0.0;
    rate_ = 0.0;
    rate_derivative_per_s_ = 0.0;
  }

  /// The force yield's limit on the rate (engine/force): running, r goes toward this instead of
  /// 1, along the same smoothstep ramp, so that slowing for a pad's force never jerks either.
  void set_rate_ceiling(double ceiling) { ceiling_ = std::clamp(ceiling, 0.0, 1.0); }
  /// Plan time continues from t_s at rest (rate 0, halted), and ramps up once set running: after
  /// an abandoned movement's return to neutral, the plan goes on at a segment that starts there.
  void restart_at(double t_s) {
    halt_now();
    plan_time_s_ = t_s;
    steady_since_s_ = t_s;
    steady_ticks_ = 0;
  }

  void advance(double dt_s) {
    const double step = ramp_s_ > 0.0 ? dt_s / ramp_s_ : 1.0;
    // The progress that gives the ceiling's rate: the inverse of 3p² − 2p³.
    const double target = !running_         ? 0.0
                          : ceiling_ >= 1.0 ? 1.0
                                            : 0.5 - std::sin(std::asin(1.0 - 2.0 * ceiling_) / 3.0);
    const double before = progress_;
    progress_ = progress_ < target ? std::min(target, progress_ + step)
                                   : std::max(target, progress_ - step);
    const double previous_rate = rate_;
    rate_ = progress_ * progress_ * (3.0 - 2.0 * progress_);
    if (previous_rate == 1.0 && rate_ == 1.0) {
      // At full rate, plan time is the last change plus n whole ticks, n / (1/T): t = k/100 is
      // then the same double `dorsa plan` samples (i/rate), not a running sum 0.01 + 0.01 + …
      // that drifts across a segment boundary, where the reference velocity steps.
      ++steady_ticks_;
      plan_time_s_ = steady_since_s_ + static_cast<double>(steady_ticks_) / (1.0 / dt_s);
    } else {
      plan_time_s_ += 0.5 * (previous_rate + rate_) * dt_s;  // trapezoid: exact for linear ramps
      steady_since_s_ = plan_time_s_;
      steady_ticks_ = 0;
    }
    // ṙ while the progress slews at full step; 0 once it sits at its target.
    const double moved = progress_ - before;
    rate_derivative_per_s_ =
        ramp_s_ > 0.0 && std::abs(moved) >= step * (1.0 - 1e-9) && progress_ > 0.0 &&
                progress_ < 1.0
            ? (moved > 0.0 ? 1.0 : -1.0) * 6.0 * progress_ * (1.0 - progress_) / ramp_s_
            : 0.0;
  }

  double plan_time_s() const { return plan_time_s_; }
  double rate() const { return rate_; }
  double rate_derivative_per_s() const { return rate_derivative_per_s_; }
  /// True once a pause has brought plan time to a standstill.
  bool halted() const { return progress_ == 0.0; }

 private:
  double ramp_s_;
  bool running_ = true;
  double progress_ = 1.0;
  double rate_ = 1.0;
  double rate_derivative_per_s_ = 0.0;
  double ceiling_ = 1.0;
  double plan_time_s_ = 0.0;
  double steady_since_s_ = 0.0;  ///< plan time when the rate last reached 1
  long long steady_ticks_ = 0;   ///< ticks at full rate since then
};

}  // namespace dorsa::engine
