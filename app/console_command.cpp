// dorsa console [--sessions DIR] [SCRIPT [--sim [--body B] | --device PATH [--baud N]]]
//               [--patient P]:
// the physiotherapist's console (app/console/).
#include <cstdlib>
#include <memory>

#include "app/command.hpp"
#include "app/console/console_app.hpp"
#include "app/exit_codes.hpp"
#include "sessions/patient_registry.hpp"

namespace dorsa::app {
namespace {

std::string home_folder_or(const char* sub, const std::string& builtin) {
  if (const char* home = std::getenv("DORSA_HOME"); home != nullptr && *home != '\0') {
    const std::filesystem::path folder = std::filesystem::path(home) / sub;
    std::error_code ec;
    if (std::filesystem::is_directory(folder, ec)) return folder.string();
  }
  return builtin;
}

}  // namespace

Command add_console_command(CLI::App& parent, const Context& context) {
  auto options = std::make_shared<console::ConsoleOptions>();
  CLI::App* cli = parent.add_subcommand(
      "console",
      "The console: choose a patient and a therapy, run and watch it live, review sessions");
  cli->add_option("script", options->script,
                  "Therapy script (.dorsa): opens on the run screen with it ready");
  cli->add_flag("--sim", options->sim, "Run on the simulated orthosis (MuJoCo); the default");
  cli->add_option("--body", options->body,
                  "Body strapped to the simulated orthosis (default medium; left/right on the run "
                  "screen changes it)");
  CLI::Option* device = cli->add_option(
      "--device", options->device,
      "Serial port of the orthosis's master controller (e.g. /dev/ttyUSB0, or the link of "
      "`dorsa master-sim`): the run screen drives it, as `dorsa run --device` does");
  cli->add_option("--baud", options->baud, "Baud rate of --device (default 115200, 8N1)")
      ->needs(device);
  cli->add_option("--patient", options->patient,
                  "Patient chosen from the start: a registry id (`dorsa patient list`) or a "
                  "profile file (TOML)");
  cli->add_option("--patients", options->patients_dir,
                  "Folder of patient profiles to choose from (default: the patient registry's, "
                  "$DORSA_HOME/patients or ~/.local/share/dorsa/patients, else the examples)");
  cli->add_option("--therapies", options->therapies_dir,
                  "Folder of therapy scripts to choose from (default: $DORSA_HOME/therapies, else "
                  "the examples)");
  cli->add_option("--sessions", options->sessions_root,
                  "Sessions folder (default: $DORSA_HOME/sessions, else "
                  "~/.local/share/dorsa/sessions)");
  cli->add_option("--controller", options->controller, "Controller (default twisting)");
  cli->add_option("--seed", options->seed, "Seed of the simulation (default 1)");
  cli->add_option("--frame-wait-ms", options->frame_wait_ms,
                  "Engineers' option: longest wait for a key between frames (default 50: 20 "
                  "frames a second; 0: draw as fast as the terminal takes it)")
      ->check(CLI::Range(0, 1000));
  cli->add_option("--frame-times", options->frame_times,
                  "Engineers' option: write each frame's drawing time (ms) to this file at exit");
  cli->get_option("--device")->excludes(cli->get_option("--sim"));
  cli->footer(
      "Keys are shown on every screen; e or Esc is an emergency stop everywhere. A closed "
      "terminal (SIGHUP) or SIGTERM during a therapy makes a protective stop; the session is "
      "recorded as stopped. Needs at least 80x24. docs/console.md.\nExit status: 0 left "
      "normally, 2 usage error or no terminal; after a signal during a therapy, the therapy's "
      "status (3 stopped, 4 safety stop, 5 fault, 6 link lost).");
  return Command{
      cli, [options, &context] {
        if (options->patients_dir.empty()) {
          // The registry's folder (`dorsa patient add` writes there), else examples.
          const std::filesystem::path registry = sessions::default_patients_root();
          std::error_code ec;
          options->patients_dir = !registry.empty() && std::filesystem::is_directory(registry, ec)
                                      ? registry.string()
                                      : std::string(DORSA_BUILTIN_EXAMPLES_DIR) + "/patients";
        }
        if (options->therapies_dir.empty())
          options->therapies_dir = home_folder_or("therapies", DORSA_BUILTIN_EXAMPLES_DIR);
        return console::run_console(*options, context);
      }};
}

}  // namespace dorsa::app
