// What a dorsa subcommand is: its CLI11 node and the action that runs when it was chosen.
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>

#include <CLI/CLI.hpp>

namespace dorsa::app {

/// Shared by every subcommand; filled before any action runs.
struct Context {
  std::filesystem::path models_dir;  ///< --models, else $DORSA_MODELS, else the built-in one
  std::ostream* out = nullptr;
  std::ostream* err = nullptr;
};

struct Command {
  CLI::App* cli = nullptr;
  std::function<int()> run;  ///< returns an ExitCode
};

// One per subcommand, each in its own <name>_command.cpp.
Command add_check_command(CLI::App& parent, const Context& context);
Command add_plan_command(CLI::App& parent, const Context& context);
Command add_report_command(CLI::App& parent, const Context& context);
Command add_sessions_command(CLI::App& parent, const Context& context);
Command add_export_command(CLI::App& parent, const Context& context);
Command add_differentiate_command(CLI::App& parent, const Context& context);
Command add_run_command(CLI::App& parent, const Context& context);
Command add_demo_command(CLI::App& parent, const Context& context);
Command add_console_command(CLI::App& parent, const Context& context);
Command add_master_sim_command(CLI::App& parent, const Context& context);

}  // namespace dorsa::app
