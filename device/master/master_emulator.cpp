#include "device/master/master_emulator.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <optional>
#include <ostream>
#include <random>

#include <fmt/format.h>
#include <signal.h>

#include "device/codec/frame_codec.hpp"
#include "device/codec/messages.hpp"
#include "device/serial/pseudo_terminal.hpp"
#include "engine/control/controller_set.hpp"
#include "engine/control/controller_settings.hpp"
#include "engine/loop/pacer.hpp"

namespace dorsa::device {

using Clock = std::chrono::steady_clock;

struct MasterEmulator::State {
  EmulatorOptions options;
  std::unique_ptr<engine::SimulatedOrthosis> plant;
  std::mt19937_64 random;

  FrameDecoder decoder;
  std::uint8_t sequence = 0;
  bool greeted = false;
  MasterState mode = MasterState::idle;
  double period_s = 0.01;
  double watchdog_s = 0.25;
  std::optional<engine::ControllerSettings> settings;
  std::optional<engine::ControllerSet> controllers;
  engine::ControllerState control_state;
  engine::ControlOutput control;
  engine::NominalTerms terms;

  // The jitter buffer: references wait here for their tick, at most kDepth of them.
  static constexpr std::size_t kDepth = 4;
  std::array<Reference, kDepth> queue{};
  std::array<std::uint8_t, kDepth> queue_sequence{};
  std::size_t queued = 0;
  Reference applied;
  std::uint8_t applied_sequence = 0;
  JointVector previous_velocity = JointVector::Zero();
  JointVector acceleration = JointVector::Zero();
  std::uint32_t ticks_since_reference = 1;
  bool host_paused = false;
  double stopping_s = 0.0;

  std::uint32_t tick = 0;
  double since_start_s = -1.0;  ///< time since the host's start; negative before
  double silent_s = 0.0;        ///< since the last valid reference or heartbeat
  bool stalled_once = false;
  double stall_left_s = 0.0;

  bool chance(double p) {
    return p > 0.0 && std::uniform_real_distribution<double>(0, 1)(random) < p;
  }
};

MasterEmulator::MasterEmulator(std::unique_ptr<State> state) : state_(std::move(state)) {}
MasterEmulator::~MasterEmulator() = default;

Result<std::unique_ptr<MasterEmulator>> MasterEmulator::create(const EmulatorOptions& options) {
  engine::PlantOptions plant_options;
  plant_options.seed = options.seed;
  Result<std::unique_ptr<engine::SimulatedOrthosis>> plant =
      engine::make_simulated_orthosis(options.models_dir, options.body, plant_options);
  if (!plant.ok()) return Result<std::unique_ptr<MasterEmulator>>::failure(plant.diagnostics);
  auto state = std::make_unique<State>();
  state->options = options;
  state->plant = std::move(*plant.value);
  // Its own stream, so the faults do not change the plant's noise for a given seed.
  state->random.seed(options.seed ^ 0x6d61737465722d73ULL);
  state->watchdog_s = options.watchdog_s;
  return Result<std::unique_ptr<MasterEmulator>>::success(
      std::unique_ptr<MasterEmulator>(new MasterEmulator(std::move(state))));
}

namespace {

/// The line as the master sees it, with the faults of the options applied on the way.
class Line {
 public:
  Line(PseudoTerminal& pty, MasterEmulator::State& s) : pty_(pty), s_(s) {}

  void send(Frame& frame) {
    frame.sequence = s_.sequence++;
    if (s_.chance(s_.options.drop)) return;
    WireFrame wire{};
    std::size_t n = encode_frame(frame, wire);
    for (std::size_t i = 0; i < n; ++i)
      if (s_.chance(s_.options.corrupt))
        wire[i] ^= static_cast<std::uint8_t>(1U << (s_.random() % 8));
    write(wire.data(), n);
    if (s_.chance(s_.options.garbage)) garbage();
  }

  /// A lone zero: ends whatever garbage went before, so the next frame stands on its own.
  void delimiter() {
    const std::uint8_t zero = 0;
    write(&zero, 1);
  }

  void garbage() {
    std::array<std::uint8_t, 24> junk{};
    const std::size_t n = 1 + s_.random() % junk.size();
    for (std::size_t i = 0; i < n; ++i)
      junk[i] = static_cast<std::uint8_t>(s_.random());
    write(junk.data(), n);
  }

  /// Reads what is there; calls on_frame for each valid frame.
  template <class F>
  void receive(F&& on_frame) {
    std::array<std::uint8_t, 512> chunk{};
    for (int reads = 0; reads < 16; ++reads) {
      const std::ptrdiff_t n = pty_.read_some(chunk);
      if (n <= 0) return;
      for (std::ptrdiff_t i = 0; i < n; ++i) {
        std::uint8_t byte = chunk[static_cast<std::size_t>(i)];
        if (s_.chance(s_.options.corrupt))
          byte ^= static_cast<std::uint8_t>(1U << (s_.random() % 8));
        if (s_.decoder.push(byte) && !s_.chance(s_.options.drop)) on_frame(s_.decoder.frame());
      }
    }
  }

 private:
  void write(const std::uint8_t* bytes, std::size_t n) {
    // A full pty buffer (nobody reading) loses bytes, as a serial line would.
    pty_.write_some({bytes, n});
  }
  PseudoTerminal& pty_;
  MasterEmulator::State& s_;
};

void ack(Line& line, MessageType type, std::uint8_t sequence, ErrorCode result = ErrorCode::none) {
  Frame f;
  encode(Ack{type, sequence, result}, f);
  line.send(f);
}

}  // namespace

MasterEmulator::End MasterEmulator::run(PseudoTerminal& pty, std::ostream& log) {
  State& s = *state_;
  Line line(pty, s);
  sigset_t quit;
  sigemptyset(&quit);
  sigaddset(&quit, SIGINT);
  sigaddset(&quit, SIGTERM);
  const timespec no_wait{0, 0};
  const auto say = [&](const std::string& what) {
    log << fmt::format("master-sim: t={:.2f} s: {}\n", s.since_start_s < 0 ? 0.0 : s.since_start_s,
                       what)
        << std::flush;
  };
  if (s.options.garbage > 0.0) line.garbage();  // garbage before the first frame

  const JointVector zero = JointVector::Zero();
  engine::Pacer pacer(s.period_s, true);
  pacer.start();
  for (;;) {
    pacer.wait_for_next_tick();
    if (sigtimedwait(&quit, nullptr, &no_wait) > 0) return End::signal;
    const bool started = s.since_start_s >= 0.0;
    if (started && s.options.vanish_at_s >= 0.0 && s.since_start_s >= s.options.vanish_at_s) {
      say("vanishing as asked (--vanish-at): the line goes dead");
      return End::vanished;
    }
    if (started && !s.stalled_once && s.options.stall_at_s >= 0.0 &&
        s.since_start_s >= s.options.stall_at_s) {
      s.stalled_once = true;
      s.stall_left_s = s.options.stall_ms / 1e3;
      say(fmt::format("stalling the line for {:.0f} ms as asked (--stall)", s.options.stall_ms));
    }
    const bool stalled = s.stall_left_s > 0.0;
    if (stalled) s.stall_left_s -= s.period_s;

    // 1. What the host sent.
    bool heard = false;
    if (!stalled) {
      line.receive([&](const Frame& f) {
        switch (f.type) {
          case MessageType::hello: {
            s.greeted = true;
            if (s.mode != MasterState::idle) say("a new hello: back to idle");
            s.mode = MasterState::idle;
            s.since_start_s = -1.0;
            s.stalled_once = false;
            if (s.options.garbage > 0.0) line.garbage();  // garbage before the first frame …
            line.delimiter();  // … which, after idle, starts with a delimiter (docs/protocol.md)
            Frame r;
            encode(HelloReply{s.options.version, s.options.firmware,
                              kCapabilityControllers | kCapabilityPadSensors | kCapabilityWatchdog |
                                  kCapabilityStop1,
                              kJointCount, kPadCount,
                              static_cast<std::uint16_t>(std::lround(s.period_s * 1e6))},
                   r);
            line.send(r);
            break;
          }
          case MessageType::configure: {
            const std::optional<Configure> c = decode_configure(f);
            if (!c || c->period_us != std::lround(s.period_s * 1e6) || c->watchdog_ms == 0) {
              ack(line, f.type, f.sequence, ErrorCode::bad_configuration);
              break;
            }
            Result<engine::ControllerSettings> loaded =
                engine::load_controller(s.options.models_dir, c->controller_name());
            if (!loaded.ok()) {
              ack(line, f.type, f.sequence, ErrorCode::unknown_controller);
              break;
            }
            if (settings_hash(loaded.value->text) != c->settings_hash) {
              ack(line, f.type, f.sequence, ErrorCode::settings_mismatch);
              break;
            }
            s.settings = std::move(*loaded.value);
            s.watchdog_s = c->watchdog_ms / 1e3;
            s.mode = MasterState::configured;
            ack(line, f.type, f.sequence);
            say(fmt::format("configured: controller {}, watchdog {} ms", s.settings->name,
                            c->watchdog_ms));
            break;
          }
          case MessageType::configure_joint: {
            const std::optional<ConfigureJoint> c = decode_configure_joint(f);
            if (!c || !s.settings) {
              ack(line, f.type, f.sequence,
                  c ? ErrorCode::bad_state : ErrorCode::bad_configuration);
              break;
            }
            // The host's gains replace the variant's (the law's structure stays the variant's,
            // checked by the hash): one implementation of each law, the engine's.
            engine::JointControlSettings& j = s.settings->joints[c->joint];
            j.r1_duty = c->gains[0];
            j.r2_duty = c->gains[1];
            j.kp_per_s = c->gains[2];
            j.kd = c->gains[3];
            j.ki_per_s2 = c->gains[4];
            j.integral_limit_duty = c->gains[5];
            j.lipschitz_duty = c->gains[6];
            j.derivative_cutoff_Hz = c->gains[7];
            ack(line, f.type, f.sequence);
            break;
          }
          case MessageType::attach_check: {
            const engine::SensorFrame frame = s.plant->sense();
            AttachReport report;
            report.pad_force_N = frame.pad_force_N;
            for (std::size_t p = 0; p < kPadCount; ++p)
              if (std::abs(frame.pad_force_N[p]) > 0.2) report.attached |= 1U << p;
            Frame r;
            encode(report, r);
            line.send(r);
            break;
          }
          case MessageType::start: {
            if (s.mode == MasterState::running && s.since_start_s < 1.0) {
              ack(line, f.type, f.sequence);  // a repeat: its first copy's answer was lost
              break;
            }
            if (s.mode != MasterState::configured || !s.settings) {
              ack(line, f.type, f.sequence, ErrorCode::bad_state);
              break;
            }
            Result<engine::ControllerSet> set =
                engine::ControllerSet::create(*s.settings, s.plant->motors(), s.period_s);
            if (!set.ok()) {
              ack(line, f.type, f.sequence, ErrorCode::bad_configuration);
              break;
            }
            s.controllers.emplace(std::move(*set.value));
            engine::ControllerSet::reset(s.control_state);
            s.applied = Reference{};
            s.applied.position_deg = s.plant->sense().angle_deg;  // hold where it is
            s.queued = 0;
            s.mode = MasterState::running;
            s.since_start_s = 0.0;
            s.silent_s = 0.0;
            ack(line, f.type, f.sequence);
            say("started: following the reference stream");
            break;
          }
          case MessageType::reference:
            if (s.mode == MasterState::running || s.mode == MasterState::paused) {
              if (const std::optional<Reference> r = decode_reference(f)) {
                if (s.queued == State::kDepth) {  // full: the oldest goes
                  for (std::size_t i = 1; i < State::kDepth; ++i) {
                    s.queue[i - 1] = s.queue[i];
                    s.queue_sequence[i - 1] = s.queue_sequence[i];
                  }
                  --s.queued;
                }
                s.queue[s.queued] = *r;
                s.queue_sequence[s.queued++] = f.sequence;
                heard = true;
              }
            }
            break;
          case MessageType::heartbeat:
            heard = true;
            break;
          case MessageType::pause:
          case MessageType::resume:
            s.host_paused = f.type == MessageType::pause;
            if (s.mode == MasterState::running || s.mode == MasterState::paused)
              s.mode = s.host_paused ? MasterState::paused : MasterState::running;
            ack(line, f.type, f.sequence);
            break;
          case MessageType::stop: {
            const std::optional<Stop> stop = decode_stop(f);
            if (!stop) break;
            ack(line, f.type, f.sequence);
            if (s.mode == MasterState::emergency || s.mode == MasterState::stopped) break;
            if (stop->category == StopCategory::cut) {
              s.mode = MasterState::emergency;
              s.plant->actuate(zero);  // in the tick the frame arrived in
              say(fmt::format("emergency stop (category 0): drive cut at tick {}", s.tick));
            } else if (s.mode != MasterState::stopping) {
              s.mode = MasterState::stopping;
              s.stopping_s = 0.0;
              s.applied.velocity_deg_s.setZero();
              say("stop (category 1): braking to rest");
            }
            break;
          }
          default:
            break;
        }
      });
    }

    // 2. The watchdog: silence while following means the host is gone.
    const bool following = s.mode == MasterState::running || s.mode == MasterState::paused;
    s.silent_s = heard ? 0.0 : s.silent_s + s.period_s;
    if (following && s.silent_s > s.watchdog_s) {
      s.mode = MasterState::watchdog_hold;
      s.queued = 0;
      s.applied.velocity_deg_s.setZero();
      s.acceleration.setZero();
      say(
          fmt::format("watchdog: no reference or heartbeat for {:.0f} ms; brought to rest, "
                      "holding until the operator starts again",
                      1e3 * s.silent_s));
    }

    // 3. This tick's reference, through the jitter buffer.
    std::uint8_t flags = 0;
    if (s.mode == MasterState::running || s.mode == MasterState::paused) {
      while (s.queued > 2) {  // late frames in a burst: catch up, keep one in hand
        for (std::size_t i = 1; i < s.queued; ++i) {
          s.queue[i - 1] = s.queue[i];
          s.queue_sequence[i - 1] = s.queue_sequence[i];
        }
        --s.queued;
        ++s.ticks_since_reference;
      }
      if (s.queued > 0) {
        s.applied = s.queue[0];
        s.applied_sequence = s.queue_sequence[0];
        for (std::size_t i = 1; i < s.queued; ++i) {
          s.queue[i - 1] = s.queue[i];
          s.queue_sequence[i - 1] = s.queue_sequence[i];
        }
        --s.queued;
        // ẍ* from the stream's velocities, over the ticks they span.
        s.acceleration = (s.applied.velocity_deg_s - s.previous_velocity) /
                         (s.period_s * static_cast<double>(s.ticks_since_reference));
        s.previous_velocity = s.applied.velocity_deg_s;
        s.ticks_since_reference = 1;
      } else {  // none in time: carry the last one on along its velocity
        s.applied.position_deg += s.applied.velocity_deg_s * s.period_s;
        ++s.ticks_since_reference;
        flags |= kTelemetryExtrapolated;
      }
    } else if (s.mode == MasterState::stopping) {
      if ((s.stopping_s += s.period_s) >= 0.5) {
        s.mode = MasterState::stopped;
        say("at rest: drive cut");
      }
    }

    // 4. The joint controllers (engine/control: the same laws as the loop's) and the plant.
    const engine::SensorFrame frame = s.plant->sense();
    const bool controlling =
        s.controllers && (s.mode == MasterState::running || s.mode == MasterState::paused ||
                          s.mode == MasterState::stopping || s.mode == MasterState::watchdog_hold);
    if (controlling) {
      const JointVector& acceleration =
          s.mode == MasterState::running || s.mode == MasterState::paused ? s.acceleration : zero;
      s.plant->nominal_model().evaluate(frame.angle_deg, s.control.velocity_deg_s,
                                        frame.pad_force_N, s.terms);
      s.controllers->step(s.control_state,
                          engine::ControlInput{s.applied.position_deg, s.applied.velocity_deg_s,
                                               acceleration, frame.angle_deg, s.terms},
                          s.control);
      s.plant->actuate(s.control.duty);
      if (s.control.saturated_count > 0) flags |= kTelemetrySaturated;
    } else {
      s.plant->actuate(zero);
    }

    // 5. Telemetry: what was measured, against which reference.
    if (s.greeted && !stalled) {
      Telemetry t;
      t.tick = s.tick;
      t.reference_sequence = s.applied_sequence;
      t.state = s.mode;
      t.faults =
          s.mode == MasterState::watchdog_hold ? static_cast<std::uint8_t>(kFaultWatchdog) : 0;
      t.flags = flags;
      t.angle_deg = frame.angle_deg;
      t.pad_force_N = frame.pad_force_N;
      Frame f;
      encode(t, f);
      line.send(f);
    }

    s.plant->advance(s.period_s);
    ++s.tick;
    if (s.since_start_s >= 0.0) s.since_start_s += s.period_s;
    pacer.end_of_work();
  }
}

}  // namespace dorsa::device
