#include "app/prepared_run.hpp"

#include <algorithm>
#include <ostream>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "app/exit_codes.hpp"
#include "app/inputs.hpp"
#include "app/realtime_priority.hpp"
#include "app/session_sink.hpp"
#include "device/serial/serial_port.hpp"
#include "dsl/text/closest_word.hpp"
#include "engine/control/controller_settings.hpp"
#include "engine/plant/body.hpp"
#include "engine/plant/fault_injection.hpp"
#include "sessions/session_paths.hpp"

namespace dorsa::app {
namespace {

/// A name that must be one of `known`, or a usage error listing them (and the likeliest).
bool known_name(std::string_view what, std::string_view plural, const std::string& name,
                const std::vector<std::string>& known, std::ostream& err) {
  for (const std::string& k : known)
    if (k == name) return true;
  const std::vector<std::string_view> names(known.begin(), known.end());
  err << "dorsa: unknown " << what << " '" << name << "'" << did_you_mean(name, names, '\'')
      << " (the " << plural << " are: " << fmt::format("{}", fmt::join(known, ", ")) << ")\n";
  return false;
}

/// Forwards every tick to the session first, then to a second sink: the session's record never
/// depends on what the other does with it.
class TeeSink final : public engine::TelemetrySink {
 public:
  TeeSink(engine::TelemetrySink& first, engine::TelemetrySink* second)
      : first_(first), second_(second) {}
  void record(const engine::TickTelemetry& tick) noexcept override {
    first_.record(tick);
    if (second_) second_->record(tick);
  }
  void event(double t_s, engine::LoopEventKind kind, std::string_view message) noexcept override {
    first_.event(t_s, kind, message);
    if (second_) second_->event(t_s, kind, message);
  }
  void event_with_details(double t_s, engine::LoopEventKind kind, std::string_view message,
                          std::string_view details_json) noexcept override {
    first_.event_with_details(t_s, kind, message, details_json);
    if (second_) second_->event_with_details(t_s, kind, message, details_json);
  }

 private:
  engine::TelemetrySink& first_;
  engine::TelemetrySink* second_;
};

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

int exit_code(engine::LoopOutcome outcome) {
  return exit_status(outcome);  // the outcome's own status (dsl/plan/outcome.hpp)
}

nlohmann::json loop_summary(const engine::LoopResult& r, const RunOptions& options) {
  nlohmann::json summary{{"loop_outcome", std::string(outcome_name(r.outcome))},
                         {"emergency_stop", r.emergency},
                         {"plan_time_s", r.plan_time_s},
                         {"ticks", r.ticks},
                         {"saturated_ticks", r.saturated_ticks},
                         {"pace",
                          {{"realtime", r.pace.ticks > 0 && r.pace.max_jitter_s > 0.0},
                           {"overruns", r.pace.overruns},
                           {"max_jitter_s", r.pace.max_jitter_s},
                           {"mean_jitter_s", r.pace.mean_jitter_s},
                           {"p50_jitter_s", r.pace.p50_jitter_s},
                           {"p99_jitter_s", r.pace.p99_jitter_s},
                           {"max_work_s", r.pace.max_work_s}}}};
  if (r.outcome == engine::LoopOutcome::safety_stop || r.outcome == engine::LoopOutcome::fault ||
      r.outcome == engine::LoopOutcome::link_lost || r.outcome == engine::LoopOutcome::refused) {
    summary["stopped_because"] = engine::describe(r.safety);
    summary["stop_reason"] = std::string(engine::safety_reason_name(r.safety.reason));
  }
  summary["stop_category"] = std::string(engine::stop_category_name(r.stop_category));
  if (r.stop_decided_s >= 0.0) summary["stop_decided_s"] = r.stop_decided_s;
  if (r.power_off_s >= 0.0) summary["power_off_s"] = r.power_off_s;
  summary["restarts"] = r.restarts;
  summary["engineer_options"] = {{"free_orthosis", options.free_orthosis},
                                 {"unperturbed", options.unperturbed},
                                 {"no_guarding", options.no_guarding}};
  summary["faults_injected"] = options.faults;
  return summary;
}

std::unique_ptr<PreparedRun> PreparedRun::prepare(const RunOptions& options, const Context& context,
                                                  std::ostream& err, int& exit_code) {
  const std::filesystem::path& models = context.models_dir;
  exit_code = kExitUsage;
  const bool on_device = !options.device.empty();
  // The body is the simulation's: on the device the patient is the body.
  if ((!on_device &&
       !known_name("body", "bodies", options.body, engine::body_names(models), err)) ||
      !known_name("controller", "controllers", options.controller, engine::controller_names(models),
                  err))
    return nullptr;
  if (on_device && device::baud_constant(options.baud) == 0) {
    err << "dorsa: --baud " << options.baud
        << " is not a standard rate (9600, 19200, 38400, 57600, 115200, 230400, 460800, "
           "921600)\n";
    return nullptr;
  }

  std::unique_ptr<PreparedRun> run(new PreparedRun);
  run->options_ = options;

  Loaded<std::optional<PatientProfile>> patient = load_patient(options.patient, err);
  if (!patient) {
    exit_code = patient.exit_code;
    return nullptr;
  }
  run->patient_ = std::move(*patient.value);

  Result<engine::PadConsistentKinematicMap> map = engine::PadConsistentKinematicMap::load(models);
  dsl::render(err, map.diagnostics, "");
  if (!map.ok()) {
    exit_code = kExitInvalidInput;
    return nullptr;
  }
  run->map_.emplace(std::move(*map.value));

  Loaded<CheckedScript> script =
      load_script(options.script, dsl::CheckOptions{run->patient(), &*run->map_}, err);
  if (!script) {
    exit_code = script.exit_code;
    return nullptr;
  }
  run->script_text_ = std::move(script.value->text);

  if (on_device) {
    device::DeviceSpec spec;
    spec.models_dir = models;
    spec.port = options.device;
    spec.baud = options.baud;
    spec.controller = options.controller;
    Result<std::unique_ptr<device::DeviceRun>> prepared =
        device::DeviceRun::prepare(script.value->plan, *run->map_, spec);
    dsl::render(err, prepared.diagnostics, run->script_text_);
    if (!prepared.ok()) {
      exit_code = kExitInvalidInput;
      return nullptr;
    }
    run->device_ = std::move(*prepared.value);
    return run->prepare_identification(models, run->device_->spec().link.period_s, err, exit_code)
               ? std::move(run)
               : nullptr;
  }

  engine::SimulationSpec spec;
  spec.models_dir = models;
  spec.body = options.body;
  spec.controller = options.controller;
  spec.plant = options.unperturbed ? engine::PlantOptions::unperturbed(options.seed)
                                   : engine::PlantOptions{};
  spec.plant.seed = options.seed;
  spec.plant.guarding = !options.no_guarding;
  spec.initial_error_deg = options.initial_error_deg;
  for (const std::string& text : options.faults) {
    Result<engine::InjectedFault> fault = engine::parse_fault(text);
    if (!fault.ok()) {
      for (const Diagnostic& d : fault.diagnostics)
        err << "dorsa: run: --fault: " << d.message << '\n';
      exit_code = kExitUsage;
      return nullptr;
    }
    spec.plant.faults.push_back(*fault.value);
  }
  Result<std::unique_ptr<engine::Simulation>> simulation =
      engine::Simulation::prepare(script.value->plan, *run->map_, spec);
  dsl::render(err, simulation.diagnostics, run->script_text_);
  if (!simulation.ok()) {
    exit_code = kExitInvalidInput;
    return nullptr;
  }
  run->simulation_ = std::move(*simulation.value);
  return run->prepare_identification(models, run->simulation_->spec().period_s, err, exit_code)
             ? std::move(run)
             : nullptr;
}

bool PreparedRun::prepare_identification(const std::filesystem::path& models, double period_s,
                                         std::ostream& err, int& exit_code) {
  // Eq. 5 on either plant: it reads what a device reports too (measured column joints and pad
  // forces), and its ψ of the measured column is the range the orthosis reached (docs/reports.md).
  Result<engine::IdentificationSettings> identification = engine::load_identification_settings(
      models / std::string(engine::kIdentificationSettingsFile));
  dsl::render(err, identification.diagnostics, "");
  if (!identification.ok()) {
    exit_code = kExitInvalidInput;
    return false;
  }
  Result<engine::TrunkImpedanceEstimator> estimator =
      engine::TrunkImpedanceEstimator::make(*map_, *identification.value, period_s);
  dsl::render(err, estimator.diagnostics, "");
  if (!estimator.ok()) {
    exit_code = kExitInvalidInput;
    return false;
  }
  identification_.emplace(std::move(*estimator.value));
  exit_code = kExitOk;
  return true;
}

bool PreparedRun::connect(std::ostream& err, int& exit_code) {
  exit_code = kExitOk;
  if (!device_ || master_) return true;
  if (const device::ConnectStatus c = device_->connect(); !c.ok()) {
    if (c.port_error != device::PortError::none) {
      err << "dorsa: " << c.message << '\n';
      exit_code = kExitUsage;
    } else {
      err << "dorsa: the orthosis on '" << options_.device << "': " << c.message << '\n';
      exit_code = kExitFault;
    }
    return false;
  }
  master_ = device_->link().identity();
  return true;
}

bool PreparedRun::start_recording(std::ostream& err) {
  sessions::SessionInfo info;
  info.software_version = DORSA_VERSION;
  info.therapy = plan().name;
  info.script_path = options_.script;
  info.script_text = script_text_;
  info.patient_id = patient_ ? patient_->id : "";
  info.controller = options_.controller;
  sessions::ColumnOptions columns;
  if (device_) {
    if (!master_) {
      err << "dorsa: the orthosis on '" << options_.device << "' is not connected\n";
      return false;
    }
    const engine::ControllerSet& controllers = device_->controllers();
    info.plant = "device";
    info.plant_model = fmt::format("master firmware {}", device_->link().identity().hello.firmware);
    info.controller_settings = {{"name", controllers.name()},
                                {"description", controllers.settings().description},
                                {"file", controllers.settings().text},
                                {"runs_on", "master"}};
    info.control_period_s = device_->spec().link.period_s;
    columns.simulation_truth = false;
  } else {
    const engine::Simulation& sim = *simulation_;
    info.plant = "sim";
    info.plant_model = options_.body;
    info.controller_settings = {{"name", sim.controllers().name()},
                                {"description", sim.controllers().settings().description},
                                {"file", sim.controllers().settings().text}};
    info.seed = options_.seed;
    info.control_period_s = sim.spec().period_s;
    columns.simulation_truth = true;
    columns.shear_cells = sim.plant().sensor_settings().pad_three_axis;
  }
  const std::filesystem::path root = options_.sessions_root.empty()
                                         ? sessions::default_sessions_root()
                                         : std::filesystem::path(options_.sessions_root);
  if (const sessions::Status s = sessions::SessionRecorder::create(
          root, info, sessions::standard_columns(columns), {}, recorder_);
      !s.ok()) {
    err << "dorsa: cannot record the session under '" << root.string() << "': " << s.error << '\n';
    return false;
  }
  return true;
}

engine::LoopResult PreparedRun::run(engine::OperatorCommands& commands,
                                    engine::TelemetrySink* also) {
  SessionSink session(*recorder_, identification_ ? &*identification_ : nullptr);
  TeeSink sink(session, also);
  engine::LoopSettings settings;
  settings.realtime = realtime();
  settings.attach_check = !options_.free_orthosis;
  if (settings.realtime) realtime_priority_ = request_realtime_priority();  // over the drawing
  if (device_) return device_->run(sink, commands, settings);
  return simulation_->run(sink, commands, settings);
}

bool PreparedRun::finish(const engine::LoopResult& result, std::ostream& err) {
  nlohmann::json summary = loop_summary(result, options_);
  if (realtime()) summary["pace"]["realtime_priority"] = realtime_priority_;
  if (device_) {
    summary["device"] = device_summary(device_->link(), *master_, options_);
    device_->disconnect();
  }
  const sessions::Status finished =
      recorder_->finish({result.outcome, result.pace.overruns, std::move(summary)});
  if (!finished.ok())
    err << "dorsa: the session could not be closed properly: " << finished.error << '\n';
  return finished.ok();
}

void PreparedRun::note(double t_s, EventKind kind, std::string_view message,
                       std::string_view details_json) {
  if (recorder_) recorder_->event(t_s, event_name(kind), message, details_json);
}

const Plan& PreparedRun::plan() const {
  return device_ ? device_->plan() : simulation_->plan();
}

const engine::SafetySettings& PreparedRun::safety() const {
  return device_ ? device_->safety() : simulation_->safety();
}

std::string PreparedRun::describe() const {
  if (device_) {
    const device::MasterIdentity* id = master();
    return fmt::format(
        "on the orthosis at {} ({} baud{}); controller {} on the master, real time",
        options_.device, options_.baud,
        id ? fmt::format(", master firmware {}, protocol {}", id->hello.firmware, id->hello.version)
           : std::string(", not connected"),
        options_.controller);
  }
  return fmt::format("on the simulated orthosis with the {} body; controller {}, seed {}, {}{}",
                     options_.body, options_.controller, options_.seed,
                     options_.realtime ? "real time" : "as fast as it runs",
                     options_.initial_error_deg > 0.0
                         ? fmt::format("; every joint starts {:g} deg off its reference",
                                       options_.initial_error_deg)
                         : std::string{});
}

std::filesystem::path PreparedRun::folder() const {
  return recorder_ ? recorder_->folder() : std::filesystem::path{};
}

}  // namespace dorsa::app
