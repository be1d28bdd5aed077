#include "app/run_session.hpp"

#include <atomic>
#include <ctime>
#include <ostream>
#include <string_view>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <pthread.h>
#include <signal.h>

#include "app/exit_codes.hpp"
#include "app/inputs.hpp"
#include "app/session_sink.hpp"
#include "dsl/plan/closest_word.hpp"
#include "engine/control/controller_settings.hpp"
#include "engine/loop/simulation.hpp"
#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "engine/plant/trunk_profile.hpp"
#include "sessions/metrics.hpp"
#include "sessions/recorder.hpp"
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

sessions::Outcome session_outcome(engine::LoopOutcome outcome) {
  switch (outcome) {
    case engine::LoopOutcome::completed:
      return sessions::Outcome::completed;
    case engine::LoopOutcome::stopped:
      return sessions::Outcome::stopped;
    case engine::LoopOutcome::safety_stop:
      return sessions::Outcome::safety_stop;
    case engine::LoopOutcome::fault:
      return sessions::Outcome::fault;
  }
  return sessions::Outcome::failed;
}

int exit_code(engine::LoopOutcome outcome) {
  switch (outcome) {
    case engine::LoopOutcome::completed:
      return kExitOk;
    case engine::LoopOutcome::stopped:
      return kExitStopped;
    case engine::LoopOutcome::safety_stop:
      return kExitSafetyStop;
    case engine::LoopOutcome::fault:
      return kExitFault;
  }
  return kExitInternal;
}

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

nlohmann::json loop_summary(const engine::LoopResult& r) {
  nlohmann::json summary{{"loop_outcome", std::string(engine::outcome_name(r.outcome))},
                         {"emergency_stop", r.emergency},
                         {"plan_time_s", r.plan_time_s},
                         {"ticks", r.ticks},
                         {"saturated_ticks", r.saturated_ticks},
                         {"pace",
                          {{"realtime", r.pace.ticks > 0 && r.pace.max_jitter_s > 0.0},
                           {"overruns", r.pace.overruns},
                           {"max_jitter_s", r.pace.max_jitter_s},
                           {"mean_jitter_s", r.pace.mean_jitter_s},
                           {"max_work_s", r.pace.max_work_s}}}};
  if (r.outcome == engine::LoopOutcome::safety_stop || r.outcome == engine::LoopOutcome::fault)
    summary["stopped_because"] = engine::describe(r.safety);
  return summary;
}

}  // namespace

int run_simulated_session(const RunOptions& options, const Context& context) {
  std::ostream& out = *context.out;
  std::ostream& err = *context.err;
  const std::filesystem::path& models = context.models_dir;

  if (!known_name("dummy", "bodies", options.body, engine::trunk_profile_names(models), err) ||
      !known_name("controller", "controllers", options.controller, engine::controller_names(models),
                  err))
    return kExitUsage;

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

  engine::SimulationSpec spec;
  spec.models_dir = models;
  spec.body = options.body;
  spec.controller = options.controller;
  spec.plant = options.unperturbed ? engine::PlantOptions::unperturbed(options.seed)
                                   : engine::PlantOptions{};
  spec.plant.seed = options.seed;
  spec.plant.guarding = !options.no_guarding;
  Result<std::unique_ptr<engine::Simulation>> simulation =
      engine::Simulation::prepare(plan, *map.value, spec);
  dsl::render(err, simulation.diagnostics, script.value->text);
  if (!simulation.ok()) return kExitInvalidInput;
  engine::Simulation& sim = **simulation.value;

  engine::OperatorCommands commands;
  const SignalWatch signals(commands);

  sessions::SessionInfo info;
  info.software_version = DORSA_VERSION;
  info.therapy = plan.name;
  info.script_path = options.script;
  info.script_text = script.value->text;
  info.patient_id = profile ? profile->id : "";
  info.plant = "sim";
  info.plant_model = options.body;
  info.controller = options.controller;
  info.controller_settings = {{"name", sim.controllers().name()},
                              {"description", sim.controllers().settings().description},
                              {"file", sim.controllers().settings().text}};
  info.seed = options.seed;
  info.control_period_s = spec.period_s;
  const std::filesystem::path root = options.sessions_root.empty()
                                         ? sessions::default_sessions_root()
                                         : std::filesystem::path(options.sessions_root);
  std::unique_ptr<sessions::SessionRecorder> recorder;
  if (const sessions::Status s = sessions::SessionRecorder::create(
          root, info, sessions::standard_columns({.simulation_truth = true}), {}, recorder);
      !s.ok()) {
    err << "dorsa: cannot record the session under '" << root.string() << "': " << s.error << '\n';
    return kExitUsage;
  }

  out << fmt::format(
      "{}: {} segments, {:.1f} s, on the simulated orthosis with the {} body; controller {}, "
      "seed {}, {}\n",
      plan.name, plan.segments.size(), plan.duration_s(), options.body, options.controller,
      options.seed, options.realtime ? "real time" : "as fast as it runs");
  out.flush();

  SessionSink sink(*recorder);
  engine::LoopSettings settings;
  settings.realtime = options.realtime;
  const engine::LoopResult result = sim.run(sink, commands, settings);

  const sessions::Status finished = recorder->finish(
      {session_outcome(result.outcome), result.pace.overruns, loop_summary(result)});
  const std::filesystem::path folder = recorder->folder();
  if (!finished.ok()) {
    err << "dorsa: the session could not be closed properly: " << finished.error << '\n';
  }

  sessions::Session session;
  if (const sessions::Status s = sessions::Session::open(folder, session); !s.ok()) {
    err << "dorsa: cannot read back the session: " << s.error << '\n';
  } else {
    const sessions::Metrics metrics = sessions::compute_metrics(session.telemetry());
    if (options.full_report) {
      out << sessions::report_text(session, metrics);
    } else {
      out << fmt::format("{} after {:.2f} s", engine::outcome_name(result.outcome),
                         result.duration_s);
      if (result.outcome == engine::LoopOutcome::safety_stop ||
          result.outcome == engine::LoopOutcome::fault)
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
  return finished.ok() ? exit_code(result.outcome) : kExitInternal;
}

}  // namespace dorsa::app
