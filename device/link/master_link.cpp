#include "device/link/master_link.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include <fmt/format.h>

namespace dorsa::device {
namespace {

double seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

}  // namespace

MasterLink::MasterLink(std::unique_ptr<SerialPort> port, const LinkSettings& settings)
    : port_(std::move(port)), settings_(settings) {}

bool MasterLink::send(Frame& frame) {
  frame.sequence = sequence_++;
  WireFrame wire{};
  const std::size_t n = encode_frame(frame, wire);
  flush_output();
  if (n == 0 || output_bytes_ + n > output_.size()) {
    ++statistics_.unsent_frames;
    return false;
  }
  std::copy_n(wire.begin(), n, output_.begin() + static_cast<std::ptrdiff_t>(output_bytes_));
  output_bytes_ += n;
  ++statistics_.sent_frames;
  flush_output();
  return true;
}

void MasterLink::flush_output() {
  if (output_bytes_ == 0 || line_gone_) return;
  const std::ptrdiff_t n = port_->write_some({output_.data(), output_bytes_});
  if (n < 0) {
    line_gone_ = true;
    return;
  }
  const auto written = static_cast<std::size_t>(n);
  std::copy(output_.begin() + n, output_.begin() + static_cast<std::ptrdiff_t>(output_bytes_),
            output_.begin());
  output_bytes_ -= written;
}

void MasterLink::poll_input() {
  std::array<std::uint8_t, 512> chunk{};
  for (int reads = 0; reads < 16 && !line_gone_; ++reads) {
    const std::ptrdiff_t n = port_->read_some(chunk);
    if (n < 0) line_gone_ = true;  // the far end hung up; the watchdog will tell
    if (n <= 0) break;
    for (std::ptrdiff_t i = 0; i < n; ++i)
      if (decoder_.push(chunk[static_cast<std::size_t>(i)])) take(decoder_.frame());
  }
}

void MasterLink::take(const Frame& frame) {
  if (frame.type == MessageType::telemetry) {
    if (const std::optional<Telemetry> t = decode_telemetry(frame)) on_telemetry(*t);
    // Its sequence numbers count the master's frames: a jump is frames lost on the way.
    return;
  }
  if (frame.type == MessageType::ack) {
    const std::optional<Ack> ack = decode_ack(frame);
    if (ack && pending_.active && ack->type == pending_.frame.type) pending_.active = false;
  }
  if (frame.type == MessageType::error) {
    if (const std::optional<Error> e = decode_error(frame))
      master_error_ = fmt::format("the master reports an error: {}", error_code_name(e->code));
  }
  if (frame.type == awaited_type_ && !awaited_seen_) {
    awaited_ = frame;
    awaited_seen_ = true;
  }
}

void MasterLink::on_telemetry(const Telemetry& t) {
  const Clock::time_point now = Clock::now();
  if (have_telemetry_) {
    statistics_.longest_silence_s =
        std::max(statistics_.longest_silence_s, seconds(now - last_telemetry_at_));
    const std::uint32_t step = t.tick - last_telemetry_.tick;
    if (step > 1) {
      ++statistics_.gaps;
      statistics_.missing_frames += step - 1;
    }
  }
  last_telemetry_ = t;
  have_telemetry_ = true;
  last_telemetry_at_ = now;
  ++statistics_.telemetry_frames;
  frame_.t_s = static_cast<double>(t.tick) * settings_.period_s;
  frame_.angle_deg = t.angle_deg;
  frame_.pad_force_N = t.pad_force_N;
  frame_.sequence = ++telemetry_count_;
  if (sent_reference_valid_[t.reference_sequence]) {
    answered_reference_ = sent_references_[t.reference_sequence];
    answered_ = true;
    if (!any_answered_ || t.reference_sequence != last_answered_) {
      const double trip_s = seconds(now - sent_at_[t.reference_sequence]);
      ++round_trip_histogram_[std::min(round_trip_histogram_.size() - 1,
                                       static_cast<std::size_t>(trip_s / kRoundTripBin_s))];
      ++statistics_.round_trips;
      statistics_.round_trip_max_s = std::max(statistics_.round_trip_max_s, trip_s);
    }
    last_answered_ = t.reference_sequence;
    any_answered_ = true;
  }
  if (stopped_ && statistics_.stop_reaction_s < 0.0 &&
      (t.state == MasterState::emergency || t.state == MasterState::stopping ||
       t.state == MasterState::stopped))
    statistics_.stop_reaction_s = seconds(now - stop_sent_at_);
  if (health_.fault == engine::PlantFault::none) {
    if (t.state == MasterState::watchdog_hold || (t.faults & kFaultWatchdog) != 0) {
      health_ = {engine::PlantFault::link,
                 "link lost: the master heard nothing for its watchdog's time, brought the "
                 "orthosis to rest and holds it"};
    } else if ((t.faults & kFaultSensor) != 0) {
      health_ = {engine::PlantFault::sensor, "the master reports a sensor fault"};
    } else if ((t.faults & kFaultMotor) != 0) {
      health_ = {engine::PlantFault::motor, "the master reports a motor driver fault"};
    } else if (t.state == MasterState::emergency && !stopped_) {
      health_ = {engine::PlantFault::motor, "the master cut its drive on its own (emergency)"};
    }
  }
}

void MasterLink::check_watchdog() {
  if (health_.fault != engine::PlantFault::none) return;
  const double silent_s = seconds(Clock::now() - last_telemetry_at_);
  if (have_telemetry_ && silent_s > settings_.watchdog_s) {
    statistics_.longest_silence_s = std::max(statistics_.longest_silence_s, silent_s);
    health_ = {engine::PlantFault::link,
               fmt::format("link lost: no valid telemetry from the master for {:.0f} ms{}",
                           1e3 * silent_s, line_gone_ ? " (the line hung up)" : "")};
  } else if (!master_error_.empty()) {
    health_ = {engine::PlantFault::link, master_error_};
  }
}

std::string MasterLink::exchange(Frame frame, MessageType answer, double timeout_s, Frame& reply) {
  awaited_type_ = answer;
  awaited_seen_ = false;
  master_error_.clear();
  const Clock::time_point until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                     std::chrono::duration<double>(timeout_s));
  const std::uint8_t first = sequence_;
  Clock::time_point next_send{};
  std::uint8_t sent_sequence = first;
  while (Clock::now() < until) {
    if (Clock::now() >= next_send) {
      Frame copy = frame;
      send(copy);
      sent_sequence = copy.sequence;
      next_send = Clock::now() + std::chrono::milliseconds(100);
    }
    port_->wait_readable(10);
    poll_input();
    if (line_gone_) return "the line hung up";
    if (!master_error_.empty()) return master_error_;
    if (awaited_seen_) {
      if (answer == MessageType::ack) {
        const std::optional<Ack> ack = decode_ack(awaited_);
        // Any copy of this exchange's frame counts (an earlier one may be answered late).
        const auto age = static_cast<std::uint8_t>(ack ? ack->sequence - first : 0);
        if (!ack || ack->type != frame.type ||
            age > static_cast<std::uint8_t>(sent_sequence - first)) {
          awaited_seen_ = false;  // an answer to an earlier exchange: wait for ours
          continue;
        }
        if (ack->result != ErrorCode::none)
          return fmt::format("the master refused {}: {}", message_name(frame.type),
                             error_code_name(ack->result));
      }
      reply = awaited_;
      return {};
    }
  }
  return fmt::format("no answer to {} within {:.1f} s", message_name(frame.type), timeout_s);
}

std::string MasterLink::handshake(const engine::ControllerSettings& controller,
                                  const JointLimits& limits) {
  Frame f;
  Frame reply;
  // A delimiter first: whatever the line held before (noise at power-up, half a frame) ends
  // here instead of gluing onto the hello.
  const std::array<std::uint8_t, 1> delimiter{0};
  port_->write_some(delimiter);
  encode(Hello{kProtocolVersion, 0}, f);
  if (std::string e = exchange(f, MessageType::hello_reply, settings_.handshake_timeout_s, reply);
      !e.empty())
    return fmt::format("no master answers on '{}': {} (is it switched on, and at {} baud?)",
                       port_->path().string(), e, port_->baud());
  const std::optional<HelloReply> hello = decode_hello_reply(reply);
  if (!hello) return "the master's hello could not be read";
  identity_.hello = *hello;
  if (hello->version != kProtocolVersion)
    return fmt::format(
        "the master speaks protocol version {}, this dorsa speaks version {}: update the "
        "master's firmware or dorsa so that they match",
        hello->version, kProtocolVersion);
  if (hello->joints != kJointCount || hello->pads != kPadCount)
    return fmt::format("the master drives {} joints and {} pads; dorsa needs {} and {}",
                       hello->joints, hello->pads, kJointCount, kPadCount);
  if ((hello->capabilities & kCapabilityControllers) == 0 ||
      (hello->capabilities & kCapabilityWatchdog) == 0)
    return "the master does not run the joint controllers with a watchdog, which dorsa needs";

  Configure configure;
  configure.period_us = static_cast<std::uint16_t>(std::lround(settings_.period_s * 1e6));
  configure.watchdog_ms = static_cast<std::uint16_t>(std::lround(settings_.watchdog_s * 1e3));
  configure.settings_hash = settings_hash(controller.text);
  if (!configure.set_controller(controller.name))
    return fmt::format("the controller's name '{}' is too long for the master", controller.name);
  encode(configure, f);
  if (std::string e = exchange(f, MessageType::ack, 2.0, reply); !e.empty()) return e;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const engine::JointControlSettings& s = controller.joints[j];
    ConfigureJoint joint;
    joint.joint = static_cast<std::uint8_t>(j);
    joint.min_deg = limits[j].min_deg;
    joint.max_deg = limits[j].max_deg;
    joint.gains = {s.r1_duty,        s.r2_duty,
                   s.kp_per_s,       s.kd,
                   s.ki_per_s2,      s.integral_limit_duty,
                   s.lipschitz_duty, s.derivative_cutoff_Hz};
    encode(joint, f);
    if (std::string e = exchange(f, MessageType::ack, 2.0, reply); !e.empty())
      return fmt::format("joint {}: {}", kJointNames[j], e);
  }
  encode_empty(MessageType::attach_check, f);
  if (std::string e = exchange(f, MessageType::attach_report, 2.0, reply); !e.empty()) return e;
  if (const std::optional<AttachReport> pads = decode_attach_report(reply)) identity_.pads = *pads;
  return {};
}

void MasterLink::start() {
  Frame f;
  Frame reply;
  encode_empty(MessageType::start, f);
  std::string failed = exchange(f, MessageType::ack, 2.0, reply);
  // The first telemetry frame: the loop's first tick must see the orthosis as it is.
  const Clock::time_point until = Clock::now() + std::chrono::seconds(1);
  while (failed.empty() && !have_telemetry_ && Clock::now() < until) {
    port_->wait_readable(10);
    poll_input();
  }
  if (failed.empty() && !have_telemetry_) failed = "it sends no telemetry";
  if (!failed.empty())
    health_ = {engine::PlantFault::link, fmt::format("the master did not start: {}", failed)};
  // The silence the watchdog judges starts now, not at the handshake's last frame.
  last_telemetry_at_ = std::max(last_telemetry_at_, Clock::now() - std::chrono::milliseconds(10));
}

engine::SensorFrame MasterLink::sense() {
  poll_input();
  check_watchdog();
  return frame_;
}

void MasterLink::actuate(const JointVector& /*duty*/) {}

void MasterLink::follow(const engine::JointReferences& references) {
  next_reference_.position_deg = references.position_deg;
  next_reference_.velocity_deg_s = references.velocity_deg_s;
  next_reference_.flags = references.hold ? static_cast<std::uint8_t>(kReferenceHold) : 0;
  have_reference_ = true;
  if (references.paused != paused_) {
    paused_ = references.paused;
    Frame f;
    encode_empty(paused_ ? MessageType::pause : MessageType::resume, f);
    if (!pending_.active) {  // pause and resume are the master's information, not its orders
      send(f);
    }
  }
}

void MasterLink::stop_drive(engine::DriveStop how) {
  if (stopped_) return;
  stopped_ = true;
  have_reference_ = false;
  Frame f;
  encode(Stop{how == engine::DriveStop::cut ? StopCategory::cut : StopCategory::controlled, 0}, f);
  stop_sent_at_ = Clock::now();
  send(f);  // at once: an emergency stop must not wait for the tick's end
  pending_ = {true, f, f.sequence, stop_sent_at_};
}

void MasterLink::advance(double /*dt_s*/) {
  const Clock::time_point now = Clock::now();
  if (have_reference_ && !stopped_) {
    Frame f;
    encode(next_reference_, f);
    const std::uint8_t sequence = sequence_;
    sent_references_[sequence] = next_reference_.position_deg;
    sent_reference_valid_[sequence] = true;
    sent_at_[sequence] = now;
    if (!send(f)) sent_reference_valid_[sequence] = false;
    have_reference_ = false;
  } else if (seconds(now - last_heartbeat_at_) >= 0.1) {
    Frame f;
    encode(Heartbeat{stopped_ ? std::uint8_t{2} : std::uint8_t{1}}, f);
    send(f);
    last_heartbeat_at_ = now;
  }
  if (pending_.active && seconds(now - pending_.sent_at) >= settings_.command_retry_s) {
    Frame f = pending_.frame;
    send(f);
    pending_.sequence = f.sequence;
    pending_.sent_at = now;
    ++statistics_.retries;
  }
  flush_output();
  poll_input();
  check_watchdog();
}

LinkStatistics MasterLink::statistics() const {
  LinkStatistics s = statistics_;
  s.received = decoder_.statistics();
  const auto percentile = [&](double q) {
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(s.round_trips - 1));
    std::uint64_t seen = 0;
    for (std::size_t bin = 0; bin < round_trip_histogram_.size(); ++bin) {
      seen += round_trip_histogram_[bin];
      if (seen > rank)  // the bin's upper edge: a conservative figure
        return std::min(static_cast<double>(bin + 1) * kRoundTripBin_s, s.round_trip_max_s);
    }
    return s.round_trip_max_s;
  };
  if (s.round_trips > 0) {
    s.round_trip_p50_s = percentile(0.50);
    s.round_trip_p99_s = percentile(0.99);
  }
  return s;
}

}  // namespace dorsa::device
