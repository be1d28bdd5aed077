// dorsa demo: the example lumbar mobilisation on the simulated orthosis with the medium
// polyurethane dummy, recorded, then reported.
#include <memory>

#include "app/command.hpp"
#include "app/run_session.hpp"

namespace dorsa::app {

Command add_demo_command(CLI::App& parent, const Context& context) {
  auto options = std::make_shared<RunOptions>();
  options->script =
      (std::filesystem::path(DORSA_BUILTIN_EXAMPLES_DIR) / "lumbar-mobilisation-b.dorsa").string();
  options->body = "medium";
  options->full_report = true;
  CLI::App* cli = parent.add_subcommand(
      "demo",
      "Run the example therapy (examples/lumbar-mobilisation-b.dorsa) on the simulated orthosis "
      "with the medium dummy and print its report");
  cli->add_option("--script", options->script, "Another script to demonstrate");
  cli->add_option("--sessions", options->sessions_root,
                  "Sessions folder (default: $DORSA_HOME/sessions, else "
                  "~/.local/share/dorsa/sessions)");
  cli->add_flag("--realtime", options->realtime, "Pace the loop by the clock");
  cli->footer("Exit status as for `dorsa run`.");
  return Command{cli, [options, &context] { return run_session(*options, context); }};
}

}  // namespace dorsa::app
