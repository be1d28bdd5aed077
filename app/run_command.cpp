// dorsa run SCRIPT (--sim [--body NAME] [--seed N] [--realtime] | --device PATH [--baud B])
//                  [--controller NAME] [--patient P] [--sessions DIR]: one therapy, recorded.
#include <memory>

#include "app/command.hpp"
#include "app/exit_codes.hpp"
#include "app/run_session.hpp"

namespace dorsa::app {

Command add_run_command(CLI::App& parent, const Context& context) {
  auto options = std::make_shared<RunOptions>();
  auto simulated = std::make_shared<bool>(false);
  auto old_dummy = std::make_shared<std::string>();
  CLI::App* cli =
      parent.add_subcommand("run", "Run a therapy on the orthosis and record it as a session");
  cli->add_option("script", options->script, "Therapy script (.dorsa)")->required();
  CLI::Option* sim = cli->add_flag("--sim", *simulated, "Run on the simulated orthosis (MuJoCo)");
  CLI::Option* device =
      cli->add_option("--device", options->device,
                      "Run on the orthosis whose master controller is on this serial port (e.g. "
                      "/dev/ttyUSB0, or the link of `dorsa master-sim`); always real time");
  sim->excludes(device);
  cli->add_option("--baud", options->baud, "Baud rate of --device (default 115200, 8N1)")
      ->needs(device);
  cli->add_option(
      "--body", options->body,
      "Body strapped to the simulated orthosis (models/bodies/): none, soft, medium, "
      "firm (the polyurethane dummies of the paper), volunteer1, volunteer2, volunteer3 "
      "(volunteer2 guarding three times harder) (default medium). Not the patient: --patient is "
      "the clinical limits profile");
  // The flag's name until 0.1.0, hidden: a script that still says --dummy is told the new name
  // instead of running on another body than it asked for.
  cli->add_option("--dummy", *old_dummy)->group("");
  cli->add_option("--controller", options->controller,
                  "Controller: twisting (default), twisting-implicit, twisting-kalman, "
                  "twisting-dob, twisting-dob-implicit, twisting-paper, twisting-paper-implicit, "
                  "pd, linear (models/controllers/; docs/control.md)");
  cli->add_option("--patient", options->patient,
                  "Patient profile (TOML, docs/patients.md): its limits apply and the session is "
                  "filed under its id");
  cli->add_option("--sessions", options->sessions_root,
                  "Sessions folder (default: $DORSA_HOME/sessions, else "
                  "~/.local/share/dorsa/sessions)");
  cli->add_option("--seed", options->seed,
                  "Seed of the simulation's sensor noise, perturbation and guarding (default 1)");
  cli->add_flag("--realtime", options->realtime,
                "Pace the loop by the clock (T = 10 ms) instead of as fast as it runs");
  cli->add_flag("--unperturbed", options->unperturbed,
                "Simulate the orthosis exactly as the controllers' nominal model (no ±20 % masses, "
                "friction and motor spread)");
  cli->add_flag("--no-guarding", options->no_guarding,
                "Volunteers do not guard (no episodes of higher resistance)");
  cli->add_option("--initial-error", options->initial_error_deg,
                  "Start every joint DEG away from its reference, signs alternating in joint "
                  "order (theta11 +, theta12 -, ...), pads attached: the controllers' convergence "
                  "(default 0; below the supervisor's max_tracking_error_deg)")
      ->option_text("DEG");
  cli->add_flag("--free-orthosis", options->free_orthosis,
                "Engineers' option: start without the attach check (the free orthosis, body "
                "'none'); recorded in the session's manifest");
  cli->add_option("--fault", options->faults,
                  "Inject a fault into the simulation (repeatable): KIND@SECONDS[:TARGET] with "
                  "KIND sensor-stuck:JOINT, sensor-noise:JOINT, sensor-dropout, motor-fail:JOINT, "
                  "spasm:AXIS, pad-off:PAD (docs/cli.md)")
      ->allow_extra_args(false)
      ->take_all()
      ->excludes(device);
  cli->footer(
      "The session folder (PATIENT/DATE-TIME-SCRIPT under the sessions folder) is the last line "
      "printed; `dorsa report` summarises it. SIGINT or SIGTERM stops the therapy along its "
      "path; a second one is an emergency stop.\nExit status: 0 completed, 1 the script or "
      "profile has errors, 2 usage error or unreadable file, 3 stopped by the operator, 4 safety "
      "stop, 5 fault, 6 the link to the orthosis was lost, 7 refused to start: a pad is not "
      "attached (docs/cli.md).");
  return Command{cli, [options, simulated, old_dummy, &context] {
                   if (!old_dummy->empty()) {
                     *context.err << "dorsa: run: --dummy is now --body (the bodies are in "
                                     "models/bodies/): --body "
                                  << *old_dummy << "\n";
                     return static_cast<int>(kExitUsage);
                   }
                   if (!options->device.empty()) return run_session(*options, context);
                   if (!*simulated) {
                     *context.err << "dorsa: run: choose the orthosis to drive: --sim (the "
                                     "simulated one) or --device PATH (the real one)\n";
                     return static_cast<int>(kExitUsage);
                   }
                   return run_session(*options, context);
                 }};
}

}  // namespace dorsa::app
