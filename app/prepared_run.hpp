// One therapy made ready to run and recorded as a session, as `dorsa run` (--sim or --device),
// `dorsa demo` and the console share it: the script checked against the pad-keeping map and the
// patient, the plant set up (the simulation, or the link to the orthosis's master: device/), then
// the session recorder; `run` drives the loop on the calling thread, `finish` closes the session
// with the loop's outcome (and, on the device, what the manifest keeps of the master and link).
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
#include "device/link/device_run.hpp"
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
  std::string device;  ///< --device: the serial port of the orthosis's master; empty: simulated
  std::uint32_t baud = 115200;  ///< --baud
  /// --free-orthosis: no attach check (the `none` body, bench work); an engineer's option,
  /// recorded in the manifest.
  bool free_orthosis = false;
  std::vector<std::string> faults;  ///< --fault KIND@SECONDS[:TARGET], simulator only
};

class PreparedRun {
 public:
  /// Loads and checks everything the options name: the simulation, or (options.device set) the
  /// run on the orthosis's master, not yet connected. On failure the diagnostics (or one line
  /// saying which file and why) are on err and `exit_code` says how to leave (1 or 2).
  static std::unique_ptr<PreparedRun> prepare(const RunOptions& options, const Context& context,
                                              std::ostream& err, int& exit_code);

  /// On the device: opens the port and shakes hands with the master (versions, configuration,
  /// the pads), which takes up to the link's handshake timeout. Nothing to do in simulation.
  /// False, with one line on err, when it failed: `exit_code` 2 for a port that cannot be opened,
  /// 5 for a master that does not answer or is incompatible. Nothing is recorded before this.
  bool connect(std::ostream& err, int& exit_code);

  /// Creates the session folder and starts its recorder (threads that inherit the caller's
  /// signal mask). False, with one line on err, when the sessions folder cannot be written.
  bool start_recording(std::ostream& err);

  /// Runs the loop on the calling thread until the orthosis is at rest. Every tick goes to the
  /// session; `also` (may be null) gets every tick and event too, after the session.
  engine::LoopResult run(engine::OperatorCommands& commands, engine::TelemetrySink* also);

  /// Closes the session with the loop's outcome, and on the device the port (another run may
  /// open it then); false, with one line on err, when the session could not be closed properly
  /// (the data written so far stays readable).
  bool finish(const engine::LoopResult& result, std::ostream& err);

  /// A line for the event log from another thread (e.g. why the console stopped the therapy).
  void note(double t_s, EventKind kind, std::string_view message,
            std::string_view details_json = "{}");

  const RunOptions& options() const { return options_; }
  bool on_device() const { return device_ != nullptr; }
  const Plan& plan() const;
  /// The supervisor's settings the run is judged by (on the device, with its link's backstop).
  const engine::SafetySettings& safety() const;
  /// Null on the device.
  const engine::Simulation* simulation() const { return simulation_.get(); }
  /// What the master said at the handshake; null in simulation and before connect().
  const device::MasterIdentity* master() const { return master_ ? &*master_ : nullptr; }
  /// One line: "on the simulated orthosis with the medium body; controller twisting, seed 1, real
  /// time", or "on the orthosis at PATH (115200 baud, master firmware 1, protocol 1); …".
  std::string describe() const;
  const std::string& script_text() const { return script_text_; }
  const PatientProfile* patient() const { return patient_ ? &*patient_ : nullptr; }
  /// True when the last real-time run got the SCHED_FIFO priority it asks for.
  bool realtime_priority() const { return realtime_priority_; }
  /// Empty until start_recording.
  std::filesystem::path folder() const;

 private:
  PreparedRun() = default;
  bool realtime() const { return options_.realtime || on_device(); }  // the master keeps time
  /// The eq. 5 estimator at the plant's tick; false (with `exit_code`) on a bad settings file.
  bool prepare_identification(const std::filesystem::path& models, double period_s,
                              std::ostream& err, int& exit_code);

  RunOptions options_;
  std::optional<PatientProfile> patient_;
  std::optional<engine::PadConsistentKinematicMap> map_;
  std::string script_text_;
  std::unique_ptr<engine::Simulation> simulation_;  ///< the simulated orthosis, or
  std::unique_ptr<device::DeviceRun> device_;       ///< the orthosis's master over its line
  std::optional<device::MasterIdentity> master_;    ///< from the handshake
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
