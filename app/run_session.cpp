#include "app/run_session.hpp"

#include <algorithm>
#include <atomic>
#include <ctime>
#include <ostream>
#include <thread>

#include <fmt/format.h>
#include <pthread.h>
#include <signal.h>

#include "app/exit_codes.hpp"
#include "app/inputs.hpp"
#include "app/session_sink.hpp"
#include "device/link/device_run.hpp"
#include "dsl/text/closest_word.hpp"
#include "engine/control/controller_settings.hpp"
#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "sessions/metrics.hpp"
#include "sessions/report.hpp"
#include "sessions/session_paths.hpp"
#include "sessions/session_reader.hpp"

namespace dorsa::app {
namespace {

/// SIGINT and SIGTERM become operator commands: the first a controlled stop, the second an
/// emergency stop. Handled by sigtimedwait on a thread of its own, with the signals blocked
/// everywhere else, so no handler and no global state is needed.
class SignalWatch {
 public:
  explicit SignalWatch(engine::OperatorCommands& commands) {
    sigemptyset(&signals_);
    sigaddset(&signals_, SIGINT);
    sigaddset(&signals_, SIGTERM);
    // Blocked before any other thread (the recorder's) starts, so they all inherit the mask.
    pthread_sigmask(SIG_BLOCK, &signals_, &previous_);
    thread_ = std::thread([this, &commands] {
      int received = 0;
      const timespec poll{0, 100'000'000};
      while (!done_.load(std::memory_order_acquire)) {
        if (sigtimedwait(&signals_, nullptr, &poll) < 0) continue;
        if (++received == 1)
          commands.stop();
        else
          commands.emergency_stop();
      }
    });
  }
  ~SignalWatch() {
    done_.store(true, std::memory_order_release);
    thread_.join();
    pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  }
  SignalWatch(const SignalWatch&) = delete;
  SignalWatch& operator=(const SignalWatch&) = delete;

 private:
  sigset_t signals_{};
  sigset_t previous_{};
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace

int run_simulated_session(const RunOptions& options, const Context& context) {
  std::ostream& out = *context.out;
  std::ostream& err = *context.err;

  int status = kExitOk;
  const std::unique_ptr<PreparedRun> run = PreparedRun::prepare(options, context, err, status);
  if (!run) return status;
  const Plan& plan = run->plan();

  engine::OperatorCommands commands;
  // Before the recorder's threads start, so that they all inherit the signal mask.
  const SignalWatch signals(commands);
  if (!run->start_recording(err)) return kExitUsage;

  out << fmt::format(
      "{}: {} segments, {:.1f} s, on the simulated orthosis with the {} body; controller {}, "
      "seed {}, {}{}\n",
      plan.name, plan.segments.size(), plan.duration_s(), options.body, options.controller,
      options.seed, options.realtime ? "real time" : "as fast as it runs",
      options.initial_error_deg > 0.0
          ? fmt::format("; every joint starts {:g} deg off its reference",
                        options.initial_error_deg)
          : std::string{});
  out.flush();

  const engine::LoopResult result = run->run(commands, nullptr);
  const bool finished = run->finish(result, err);
  const std::filesystem::path folder = run->folder();

  sessions::Session session;
  if (const sessions::Status s = sessions::Session::open(folder, session); !s.ok()) {
    err << "dorsa: cannot read back the session: " << s.error << '\n';
  } else {
    const sessions::Metrics metrics = sessions::compute_metrics(session.telemetry());
    if (options.full_report) {
      out << sessions::report_text(session, metrics);
    } else {
      out << fmt::format("{} after {:.2f} s", outcome_name(result.outcome), result.duration_s);
      if (result.outcome == engine::LoopOutcome::safety_stop ||
          result.outcome == engine::LoopOutcome::fault ||
          result.outcome == engine::LoopOutcome::link_lost ||
          result.outcome == engine::LoopOutcome::refused)
        out << ": " << engine::describe(result.safety);
      if (metrics.max_abs_error_deg)
        out << fmt::format("; settled tracking error max {:.3f} deg ({}), RMS {:.3f} deg",
                           *metrics.max_abs_error_deg, metrics.max_abs_error_joint.value_or("?"),
                           metrics.rms_error_deg.value_or(0.0));
      out << '\n';
    }
  }
  out << folder.string() << '\n';
  out.flush();
  return finished ? exit_status(result.outcome) : kExitInternal;
}

namespace {

/// What a device session's manifest keeps of the master and the link (docs/protocol.md).
nlohmann::json device_summary(const device::MasterLink& link, const device::MasterIdentity& id,
                              const RunOptions& options) {
  const device::LinkStatistics s = link.statistics();
  nlohmann::json pads = nlohmann::json::array();
  for (std::size_t p = 0; p < kPadCount; ++p)
    pads.push_back({{"pad", std::string(pad_name(p))},
                    {"force_N", id.pads.pad_force_N[p]},
                    {"attached", (id.pads.attached >> p & 1U) != 0}});
  return {{"path", options.device},
          {"baud", options.baud},
          {"protocol_version", id.hello.version},
          {"master_firmware", id.hello.firmware},
          {"master_capabilities", id.hello.capabilities},
          {"master_state_at_end", std::string(device::master_state_name(link.master_state()))},
          {"attach_check", pads},
          {"link",
           {{"frames_received", s.received.frames},
            {"telemetry_frames", s.telemetry_frames},
            {"frames_sent", s.sent_frames},
            {"frames_not_sent", s.unsent_frames},
            {"bytes_received", s.received.bytes},
            {"crc_errors", s.received.crc_errors},
            {"malformed_frames", s.received.malformed},
            {"oversized_frames", s.received.oversized},
            {"resyncs", s.received.resyncs},
            {"discarded_bytes", s.received.discarded_bytes},
            {"gaps", s.gaps},
            {"missing_frames", s.missing_frames},
            {"command_retries", s.retries},
            {"longest_silence_s", s.longest_silence_s},
            {"round_trips", s.round_trips},
            {"round_trip_p50_s", s.round_trip_p50_s},
            {"round_trip_p99_s", s.round_trip_p99_s},
            {"round_trip_max_s", s.round_trip_max_s},
            {"stop_reaction_s", s.stop_reaction_s >= 0.0 ? nlohmann::json(s.stop_reaction_s)
                                                         : nlohmann::json(nullptr)}}}};
}

}  // namespace

int run_device_session(const RunOptions& options, const Context& context) {
  std::ostream& out = *context.out;
  std::ostream& err = *context.err;
  const std::filesystem::path& models = context.models_dir;

  const std::vector<std::string> controllers = engine::controller_names(models);
  if (std::find(controllers.begin(), controllers.end(), options.controller) == controllers.end()) {
    const std::vector<std::string_view> names(controllers.begin(), controllers.end());
    err << "dorsa: unknown controller '" << options.controller << "'"
        << did_you_mean(options.controller, names, '\'')
        << " (the controllers are: " << fmt::format("{}", fmt::join(controllers, ", ")) << ")\n";
    return kExitUsage;
  }
  if (device::baud_constant(options.baud) == 0) {
    err << "dorsa: --baud " << options.baud
        << " is not a standard rate (9600, 19200, 38400, 57600, 115200, 230400, 460800, "
           "921600)\n";
    return kExitUsage;
  }
  const Loaded<std::optional<PatientProfile>> patient = load_patient(options.patient, err);
  if (!patient) return patient.exit_code;
  Result<engine::PadConsistentKinematicMap> map = engine::PadConsistentKinematicMap::load(models);
  dsl::render(err, map.diagnostics, "");
  if (!map.ok()) return kExitInvalidInput;
  const PatientProfile* profile = *patient.value ? &**patient.value : nullptr;
  Loaded<CheckedScript> script =
      load_script(options.script, dsl::CheckOptions{profile, &*map.value}, err);
  if (!script) return script.exit_code;
  const Plan& plan = script.value->plan;

  device::DeviceSpec spec;
  spec.models_dir = models;
  spec.port = options.device;
  spec.baud = options.baud;
  spec.controller = options.controller;
  Result<std::unique_ptr<device::DeviceRun>> prepared =
      device::DeviceRun::prepare(plan, *map.value, spec);
  dsl::render(err, prepared.diagnostics, script.value->text);
  if (!prepared.ok()) return kExitInvalidInput;
  device::DeviceRun& orthosis = **prepared.value;

  engine::OperatorCommands commands;
  const SignalWatch signals(commands);  // before the recorder's threads: they inherit the mask
  if (const device::ConnectStatus c = orthosis.connect(); !c.ok()) {
    if (c.port_error != device::PortError::none) {
      err << "dorsa: " << c.message << '\n';
      return kExitUsage;
    }
    err << "dorsa: the orthosis on '" << options.device << "': " << c.message << '\n';
    return kExitFault;
  }
  device::MasterLink& link = orthosis.link();
  const device::MasterIdentity identity = link.identity();

  sessions::SessionInfo info;
  info.software_version = DORSA_VERSION;
  info.therapy = plan.name;
  info.script_path = options.script;
  info.script_text = script.value->text;
  info.patient_id = profile ? profile->id : "";
  info.plant = "device";
  info.plant_model = fmt::format("master firmware {}", identity.hello.firmware);
  info.controller = options.controller;
  info.controller_settings = {{"name", orthosis.controllers().name()},
                              {"description", orthosis.controllers().settings().description},
                              {"file", orthosis.controllers().settings().text},
                              {"runs_on", "master"}};
  info.control_period_s = spec.link.period_s;
  const std::filesystem::path root = options.sessions_root.empty()
                                         ? sessions::default_sessions_root()
                                         : std::filesystem::path(options.sessions_root);
  std::unique_ptr<sessions::SessionRecorder> recorder;
  if (const sessions::Status s = sessions::SessionRecorder::create(
          root, info, sessions::standard_columns({.simulation_truth = false}), {}, recorder);
      !s.ok()) {
    err << "dorsa: cannot record the session under '" << root.string() << "': " << s.error << '\n';
    return kExitUsage;
  }
  out << fmt::format(
             "{}: {} segments, {:.1f} s, on the orthosis at {} ({} baud, master firmware {}, "
             "protocol {}); controller {} on the master, real time",
             plan.name, plan.segments.size(), plan.duration_s(), options.device, options.baud,
             identity.hello.firmware, identity.hello.version, options.controller)
      << '\n';
  out.flush();

  SessionSink sink(*recorder);
  engine::LoopSettings loop;
  loop.attach_check = !options.free_orthosis;  // the engineer's option, recorded in the summary
  const engine::LoopResult result = orthosis.run(sink, commands, loop);
  nlohmann::json summary = loop_summary(result, options);
  summary["device"] = device_summary(link, identity, options);
  const sessions::Status finished =
      recorder->finish({result.outcome, result.pace.overruns, summary});
  const std::filesystem::path folder = recorder->folder();
  if (!finished.ok())
    err << "dorsa: the session could not be closed properly: " << finished.error << '\n';

  sessions::Session session;
  if (const sessions::Status s = sessions::Session::open(folder, session); !s.ok()) {
    err << "dorsa: cannot read back the session: " << s.error << '\n';
  } else {
    const sessions::Metrics metrics = sessions::compute_metrics(session.telemetry());
    out << fmt::format("{} after {:.2f} s", outcome_name(result.outcome), result.duration_s);
    if (result.outcome == engine::LoopOutcome::safety_stop ||
        result.outcome == engine::LoopOutcome::fault ||
        result.outcome == engine::LoopOutcome::link_lost)
      out << ": " << engine::describe(result.safety);
    if (metrics.max_abs_error_deg)
      out << fmt::format("; settled tracking error max {:.3f} deg ({}), RMS {:.3f} deg",
                         *metrics.max_abs_error_deg, metrics.max_abs_error_joint.value_or("?"),
                         metrics.rms_error_deg.value_or(0.0));
    out << '\n';
  }
  out << folder.string() << '\n';
  out.flush();
  return finished.ok() ? exit_status(result.outcome) : kExitInternal;
}

}  // namespace dorsa::app
