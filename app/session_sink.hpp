// Connects the engine's telemetry to a session recording: each tick becomes one record of the
// standard columns (docs/sessions.md), each loop event a line of the event log.
#pragma once

#include <cstddef>
#include <vector>

#include "engine/identification/trunk_impedance_estimator.hpp"
#include "engine/loop/telemetry_sink.hpp"
#include "sessions/recorder.hpp"

namespace dorsa::app {

class SessionSink final : public engine::TelemetrySink {
 public:
  /// The recorder must outlive the sink; its schema holds the standard columns. With an
  /// estimator, each tick feeds it (eq. 5), its figures fill the posture, stiffness and damping
  /// columns, and a `stiffness_identified` event logs them when an axis is first identified,
  /// every kIdentifiedEvery_s after, and when the drive is cut.
  explicit SessionSink(sessions::SessionRecorder& recorder,
                       engine::TrunkImpedanceEstimator* identification = nullptr);

  static constexpr double kIdentifiedEvery_s = 30.0;

  void record(const engine::TickTelemetry& tick) noexcept override;
  void event(double t_s, engine::LoopEventKind kind, std::string_view message) noexcept override;
  void event_with_details(double t_s, engine::LoopEventKind kind, std::string_view message,
                          std::string_view details_json) noexcept override;

 private:
  /// One standard column of the schema and what fills it.
  struct Filled {
    std::size_t column;
    sessions::StandardColumn group;
    std::size_t element;
    sessions::ColumnSource source;  ///< recorded only on a tick of a plant that has it
  };
  void log_identified(double t_s) noexcept;

  sessions::SessionRecorder& recorder_;
  engine::TrunkImpedanceEstimator* identification_;
  double last_identified_s_ = -1.0;  ///< when the last stiffness event was logged (−1: never)
  bool was_valid_ = false;
  sessions::Record record_;
  std::vector<Filled> columns_;  ///< made once: record() allocates nothing
};

}  // namespace dorsa::app
