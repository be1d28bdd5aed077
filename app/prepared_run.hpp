// One therapy on the simulated orthosis made ready to run and recorded as a session, as
// `dorsa run --sim`, `dorsa demo` and the console share it: the script checked against the
// pad-keeping map and the patient, the simulation set up, then the session recorder; `run` drives
// the loop on the calling thread, `finish` closes the session with the loop's outcome.
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/command.hpp"
#include "dsl/dsl.hpp"
#include "engine/identification/trunk_impedance_estimator.hpp"
#include "engine/loop/operator_commands.hpp"
#include "engine/loop/simulation.hpp"
#include "engine/loop/therapy_loop.hpp"
#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "sessions/recorder.hpp"

namespace dorsa::app {

struct RunOptions {
  std::string script;
  std::string patient;          ///< profile path; empty: anonymous
  std::string body = "medium";  ///< --body: a profile of the models' bodies
  std::string controller = "twisting";
  std::string sessions_root;  ///< empty: the default (sessions/session_paths.hpp)
  std::uint64_t seed = 1;
  bool realtime = false;
  bool unperturbed = false;        ///< the plant exactly as the nominal model (engineers' option)
  bool no_guarding = false;        ///< volunteers never guard (engineers' option)
  double initial_error_deg = 0.0;  ///< --initial-error: every joint starts this far off
  bool full_report = false;        ///< print the whole report (demo), not a summary
  std::string device;              ///< --device: the serial port of the orthosis's master
  std::uint32_t baud = 115200;     ///< --baud
  /// --free-orthosis: no attach check (the `none` body, bench work); an engineer's option,
  /// recorded in the manifest.
  bool free_orthosis = false;
  std::vector<std::string> faults;  ///< --fault KIND@SECONDS[:TARGET], simulator only
};

class PreparedRun {
 public:
  /// Loads and checks everything the options name. On failure the diagnostics (or one line
  /// saying which file and why) are on err and `exit_code` says how to leave (1 or 2).
  static std::unique_ptr<PreparedRun> prepare(const RunOptions& options, const Context& context,
                                              std::ostream& err, int& exit_code);

  /// Creates the session folder and starts its recorder (threads that inherit the caller's
  /// signal mask). False, with one line on err, when the sessions folder cannot be written.
  bool start_recording(std::ostream& err);

  /// Runs the loop on the calling thread until the orthosis is at rest. Every tick goes to the
  /// session; `also` (may be null) gets every tick and event too, after the session.
  engine::LoopResult run(engine::OperatorCommands& commands, engine::TelemetrySink* also);

  /// Closes the session with the loop's outcome; false, with one line on err, when it could not
  /// be closed properly (the data written so far stays readable).
  bool finish(const engine::LoopResult& result, std::ostream& err);

  /// A line for the event log from another thread (e.g. why the console stopped the therapy).
  void note(double t_s, std::string_view kind, std::string_view message,
            std::string_view details_json = "{}");

  const RunOptions& options() const { return options_; }
  const Plan& plan() const { return simulation_->plan(); }
  const std::string& script_text() const { return script_text_; }
  const PatientProfile* patient() const { return patient_ ? &*patient_ : nullptr; }
  const engine::Simulation& simulation() const { return *simulation_; }
  /// True when the last real-time run got the SCHED_FIFO priority it asks for.
  bool realtime_priority() const { return realtime_priority_; }
  /// Empty until start_recording.
  std::filesystem::path folder() const;

 private:
  PreparedRun() = default;

  RunOptions options_;
  std::optional<PatientProfile> patient_;
  std::optional<engine::PadConsistentKinematicMap> map_;
  std::string script_text_;
  std::unique_ptr<engine::Simulation> simulation_;
  /// Eq. 5 on the session's ticks, through the map the references follow (docs/force.md).
  std::optional<engine::TrunkImpedanceEstimator> identification_;
  std::unique_ptr<sessions::SessionRecorder> recorder_;
  bool realtime_priority_ = false;
};

/// The exit status (docs/cli.md) of a loop's outcome, which is also the session's
/// (dsl/plan/outcome.hpp: one enum, one table).
int exit_code(engine::LoopOutcome outcome);

/// What the manifest's `summary` holds about the loop: outcome, pace, why it stopped.
nlohmann::json loop_summary(const engine::LoopResult& result, const RunOptions& options);

}  // namespace dorsa::app
