// Commands an operator (console thread) posts to the control thread: lock-free flags and
// counters the next tick reads before anything else. Counters make each stop and each restart
// a distinct command: a restart is never inferred from a flag left over from before.
#pragma once

#include <atomic>
#include <cstdint>

namespace dorsa::engine {

class OperatorCommands {
 public:
  /// Category 2: the plan slows to a halt along its path and is held there under control.
  void pause() { paused_.store(true, std::memory_order_release); }
  /// Ends a pause; after a stop (any category) it is the explicit command that alone restarts
  /// motion, from the measured posture (engine/safety/stop_sequence.hpp).
  void resume() {
    paused_.store(false, std::memory_order_release);
    resumes_.fetch_add(1, std::memory_order_acq_rel);
  }
  /// Controlled stop, category 1: the movement slows to rest along its path, then the drive is
  /// cut.
  void stop() { stops_.fetch_add(1, std::memory_order_acq_rel); }
  /// Emergency stop, category 0: the drive is cut at the next tick (≤ T = 10 ms), the motors
  /// brake; it overrides every mode.
  void emergency_stop() { emergencies_.fetch_add(1, std::memory_order_acq_rel); }

  bool pause_requested() const { return paused_.load(std::memory_order_acquire); }
  bool stop_requested() const { return stop_count() > 0; }
  bool emergency_stop_requested() const { return emergency_count() > 0; }
  std::uint32_t stop_count() const { return stops_.load(std::memory_order_acquire); }
  std::uint32_t emergency_count() const { return emergencies_.load(std::memory_order_acquire); }
  std::uint32_t resume_count() const { return resumes_.load(std::memory_order_acquire); }

 private:
  std::atomic<bool> paused_{false};
  std::atomic<std::uint32_t> stops_{0};
  std::atomic<std::uint32_t> emergencies_{0};
  std::atomic<std::uint32_t> resumes_{0};
};

}  // namespace dorsa::engine
