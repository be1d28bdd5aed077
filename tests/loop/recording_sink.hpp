// A TelemetrySink for tests: keeps the figures a closed-loop test asserts, and the events.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "engine/loop/telemetry_sink.hpp"

namespace dorsa::engine::testing {

class RecordingSink final : public TelemetrySink {
 public:
  struct Event {
    double t_s;
    LoopEventKind kind;
    std::string message;
  };

  explicit RecordingSink(double settle_s = 5.0) : settle_s_(settle_s) {}

  void record(const TickTelemetry& tick) noexcept override {
    ++ticks_;
    last_ = tick;
    // Yielding ticks track a reference too (the plan plus the force yield, docs/force.md).
    if ((tick.mode != LoopMode::run && tick.mode != LoopMode::yielding) || tick.t_s < settle_s_)
      return;
    ++settled_;
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const double e = std::abs(tick.measured_deg[j] - tick.reference_deg[j]);
      max_error_deg_[j] = std::max(max_error_deg_[j], e);
      sum_sq_[j] += e * e;
      if (tick.has_truth) {
        const double truth_error = std::abs(tick.truth.angle_deg[j] - tick.reference_deg[j]);
        max_true_error_deg_[j] = std::max(max_true_error_deg_[j], truth_error);
      }
    }
    for (std::size_t p = 0; p < kPadCount; ++p)
      max_pad_N_[p] = std::max(max_pad_N_[p], std::abs(tick.pad_force_N[p]));
    if (tick.has_truth)
      for (TrunkAxis axis : kTrunkAxes)
        max_trunk_error_deg_ =
            std::max(max_trunk_error_deg_, std::abs(tick.truth.trunk[axis] - tick.planned[axis]));
  }

  void event(double t_s, LoopEventKind kind, std::string_view message) noexcept override {
    events_.push_back({t_s, kind, std::string(message)});
  }

  double max_error_deg() const {
    return *std::max_element(max_error_deg_.begin(), max_error_deg_.end());
  }
  double max_error_deg(std::size_t joint) const { return max_error_deg_[joint]; }
  /// The joint with the largest settled error.
  std::size_t worst_joint() const {
    return static_cast<std::size_t>(std::max_element(max_error_deg_.begin(), max_error_deg_.end()) -
                                    max_error_deg_.begin());
  }
  double max_true_error_deg() const {
    return *std::max_element(max_true_error_deg_.begin(), max_true_error_deg_.end());
  }
  double rms_error_deg(std::size_t joint) const {
    return settled_ == 0 ? 0.0 : std::sqrt(sum_sq_[joint] / static_cast<double>(settled_));
  }
  double max_pad_force_N() const { return *std::max_element(max_pad_N_.begin(), max_pad_N_.end()); }
  double max_trunk_error_deg() const { return max_trunk_error_deg_; }
  std::size_t ticks() const { return ticks_; }
  std::size_t settled_ticks() const { return settled_; }
  const TickTelemetry& last() const { return last_; }
  const std::vector<Event>& events() const { return events_; }
  bool has_event(LoopEventKind kind) const {
    return std::any_of(events_.begin(), events_.end(),
                       [kind](const Event& e) { return e.kind == kind; });
  }

 private:
  double settle_s_;
  std::size_t ticks_ = 0, settled_ = 0;
  std::array<double, kJointCount> max_error_deg_{}, max_true_error_deg_{}, sum_sq_{};
  std::array<double, kPadCount> max_pad_N_{};
  double max_trunk_error_deg_ = 0.0;
  TickTelemetry last_;
  std::vector<Event> events_;
};

}  // namespace dorsa::engine::testing
