// Connects the engine's telemetry to a session recording: each tick becomes one record of the
// standard columns (docs/sessions.md), each loop event a line of the event log.
#pragma once

#include <cstddef>
#include <vector>

#include "engine/loop/telemetry_sink.hpp"
#include "sessions/recorder.hpp"

namespace dorsa::app {

class SessionSink final : public engine::TelemetrySink {
 public:
  /// The recorder must outlive the sink; its schema holds the standard columns.
  explicit SessionSink(sessions::SessionRecorder& recorder);

  void record(const engine::TickTelemetry& tick) noexcept override;
  void event(double t_s, engine::LoopEventKind kind, std::string_view message) noexcept override;

 private:
  /// One standard column of the schema and what fills it.
  struct Filled {
    std::size_t column;
    sessions::StandardColumn group;
    std::size_t element;
    sessions::ColumnSource source;  ///< recorded only on a tick of a plant that has it
  };
  sessions::SessionRecorder& recorder_;
  sessions::Record record_;
  std::vector<Filled> columns_;  ///< made once: record() allocates nothing
};

}  // namespace dorsa::app
