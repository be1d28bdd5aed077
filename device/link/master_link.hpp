// The orthosis's master controller behind the engine's Plant interface (engine/model/plant.hpp):
// the loop's references go out every tick, the master's telemetry comes back, and a watchdog
// turns a silent line into a link fault. The 23 joint controllers run on the master (§3.2); the
// loop's own controllers only estimate for the record (docs/protocol.md, "Who controls").
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "device/codec/frame_codec.hpp"
#include "device/codec/messages.hpp"
#include "device/link/link_statistics.hpp"
#include "device/serial/serial_port.hpp"
#include "dsl/plan/kinematic_map.hpp"
#include "engine/control/controller_settings.hpp"
#include "engine/model/plant.hpp"

namespace dorsa::device {

struct LinkSettings {
  double period_s = 0.01;
  /// No valid telemetry for this long: the link is lost (a fault). Shorter gaps are ridden
  /// through; the master's own watchdog uses the same time.
  double watchdog_s = 0.25;
  double handshake_timeout_s = 3.0;  ///< for the hello's answer
  double command_retry_s = 0.05;     ///< an unacknowledged command is sent again this often
};

/// What the handshake learned.
struct MasterIdentity {
  HelloReply hello;
  AttachReport pads;
};

class MasterLink final : public engine::Plant {
 public:
  MasterLink(std::unique_ptr<SerialPort> port, const LinkSettings& settings);

  /// Before the session: hello (the versions must match), configure (T, watchdog, the variant
  /// and every joint's limits and gains), the pads. Empty on success, else why not (one line).
  std::string handshake(const engine::ControllerSettings& controller, const JointLimits& limits);

  /// Right before the loop's first tick (the master's watchdog runs from here): start, and a
  /// first telemetry frame. A failure is a link fault the first tick finds.
  void start();

  // Plant
  engine::SensorFrame sense() override;
  void actuate(const JointVector& duty) override;  ///< ignored: the master's controllers drive
  void advance(double dt_s) override;
  engine::PlantHealth health() const override { return health_; }
  void follow(const engine::JointReferences& references) override;
  void stop_drive(engine::DriveStop how) override;
  const JointVector* answered_reference() const override {
    return answered_ ? &answered_reference_ : nullptr;
  }

  const MasterIdentity& identity() const { return identity_; }
  LinkStatistics statistics() const;
  /// The master's last reported state.
  MasterState master_state() const { return last_telemetry_.state; }
  const std::filesystem::path& path() const { return port_->path(); }
  std::uint32_t baud() const { return port_->baud(); }

 private:
  using Clock = std::chrono::steady_clock;

  bool send(Frame& frame);  ///< assigns the sequence; false when the line could not take it
  void flush_output();
  void poll_input();
  void take(const Frame& frame);
  void on_telemetry(const Telemetry& telemetry);
  void check_watchdog();
  /// Waits (up to timeout) for a frame of `type`, sending `frame` again every retry; while
  /// waiting, an error message ends the wait.
  std::string exchange(Frame frame, MessageType answer, double timeout_s, Frame& reply);

  std::unique_ptr<SerialPort> port_;
  LinkSettings settings_;
  FrameDecoder decoder_;
  std::array<std::uint8_t, 2048> output_{};  ///< bytes the line has not taken yet
  std::size_t output_bytes_ = 0;
  std::uint8_t sequence_ = 0;
  LinkStatistics statistics_;

  MasterIdentity identity_;
  Telemetry last_telemetry_;
  bool have_telemetry_ = false;
  std::uint32_t telemetry_count_ = 0;
  Clock::time_point last_telemetry_at_{};
  engine::SensorFrame frame_;
  engine::PlantHealth health_;
  bool line_gone_ = false;

  /// Every reference sent, by its frame's sequence: the one each telemetry frame answers.
  std::array<JointVector, 256> sent_references_{};
  std::array<bool, 256> sent_reference_valid_{};
  std::array<Clock::time_point, 256> sent_at_{};
  std::uint8_t last_answered_ = 0;
  bool any_answered_ = false;
  /// Round trips in 0.1 ms bins to 100 ms, then the rest: percentiles without allocation.
  static constexpr double kRoundTripBin_s = 1e-4;
  std::array<std::uint32_t, 1001> round_trip_histogram_{};
  Clock::time_point stop_sent_at_{};
  JointVector answered_reference_ = JointVector::Zero();
  bool answered_ = false;

  Reference next_reference_;
  bool have_reference_ = false;
  bool paused_ = false;
  bool stopped_ = false;
  /// A command that must not be lost, sent again until acknowledged.
  struct Pending {
    bool active = false;
    Frame frame;
    std::uint8_t sequence = 0;
    Clock::time_point sent_at{};
  } pending_;
  Clock::time_point last_heartbeat_at_{};
  /// The handshake's wait for a reply.
  Frame awaited_{};
  MessageType awaited_type_ = MessageType::ack;
  bool awaited_seen_ = false;
  std::string master_error_;
};

}  // namespace dorsa::device
