// The dorsa command: wires the libraries together, holds no logic a library test could not reach.
#include <cstdlib>
#include <exception>
#include <iostream>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/command.hpp"
#include "app/exit_codes.hpp"
#include "app/registry_commands.hpp"

namespace {

std::filesystem::path default_models_dir() {
  if (const char* env = std::getenv("DORSA_MODELS"); env != nullptr && *env != '\0') return env;
  return DORSA_BUILTIN_MODELS_DIR;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace dorsa::app;
  Context context{default_models_dir(), &std::cout, &std::cerr};

  CLI::App cli{
      "Dorsa drives an active back orthosis through therapies written by physiotherapists.",
      "dorsa"};
  cli.set_version_flag("--version", DORSA_VERSION);
  cli.add_option("--models", context.models_dir,
                 "Folder of the orthosis models and settings (default: $DORSA_MODELS, else the "
                 "installed models)")
      ->check(CLI::ExistingDirectory);
  cli.require_subcommand(1);
  cli.footer(
      "Exit status: 0 success, 1 invalid input, 2 usage error or unreadable file, "
      "3 stopped by the operator, 4 safety stop, 5 fault, 6 link lost. See docs/cli.md.");

  // One subcommand a line.
  // clang-format off
  const std::vector<Command> commands{
      add_run_command(cli, context),
      add_demo_command(cli, context),
      add_master_sim_command(cli, context),
      add_check_command(cli, context),
      add_plan_command(cli, context),
      add_report_command(cli, context),
      add_sessions_command(cli, context),
      add_export_command(cli, context),
      add_differentiate_command(cli, context),
      add_console_command(cli, context),
      add_patient_command(cli, context),
      add_progress_command(cli, context),
  };
  // clang-format on

  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& help) {
    return cli.exit(help);
  } catch (const CLI::CallForAllHelp& help) {
    return cli.exit(help);
  } catch (const CLI::CallForVersion& version) {
    return cli.exit(version);
  } catch (const CLI::ParseError& error) {
    std::cerr << "dorsa: " << error.what() << "\nRun 'dorsa --help' for usage.\n";
    return kExitUsage;
  }

  try {
    for (const Command& command : commands)
      if (command.cli->parsed()) return command.run();
  } catch (const std::exception& error) {
    std::cerr << "dorsa: internal error: " << error.what() << '\n';
    return kExitInternal;
  }
  return kExitUsage;
}
