// dorsa check FILE… [--patient P] [--kinematics FILE]: every diagnostic on stderr, one summary
// line per valid script on stdout.
#include <algorithm>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "app/command.hpp"
#include "app/exit_codes.hpp"
#include "app/inputs.hpp"
#include "dsl/dsl.hpp"
#include "dsl/language_limits.hpp"

namespace dorsa::app {
namespace {

struct CheckOptions {
  std::vector<std::string> scripts;
  std::string patient;
  std::string kinematics;
  bool linear = false;
};

std::size_t warnings_in(const Diagnostics& diagnostics) {
  return static_cast<std::size_t>(
      std::count_if(diagnostics.begin(), diagnostics.end(),
                    [](const Diagnostic& d) { return d.severity == Severity::warning; }));
}

int run_check(const CheckOptions& options, const Context& context) {
  std::ostream& out = *context.out;
  std::ostream& err = *context.err;

  const Loaded<std::optional<PatientProfile>> patient = load_patient(options.patient, err);
  if (!patient) return patient.exit_code;
  // The joints' mechanical limits, judged on the path `dorsa run` tracks (the pad-keeping map of
  // the models folder), or with --linear on the linear map's.
  const Loaded<std::unique_ptr<KinematicMap>> map =
      load_kinematic_map(options.linear, options.kinematics, context.models_dir, err);
  if (!map) return map.exit_code;

  const dsl::CheckOptions check{*patient.value ? &**patient.value : nullptr, map.value->get()};
  int status = kExitOk;
  for (const std::string& path : options.scripts) {
    const auto text = read_or_complain(path, dsl::kMaxScriptBytes, err);
    if (!text) {
      status = kExitUsage;
      continue;
    }
    const Result<Plan> plan = dsl::check_script(*text, path, check);
    dsl::render(err, plan.diagnostics, *text);
    if (plan.ok()) {
      out << dsl::summary_line(*plan.value, warnings_in(plan.diagnostics)) << '\n';
    } else if (status == kExitOk) {
      status = kExitInvalidInput;
    }
  }
  out.flush();
  return status;
}

}  // namespace

Command add_check_command(CLI::App& parent, const Context& context) {
  auto options = std::make_shared<CheckOptions>();
  CLI::App* cli = parent.add_subcommand(
      "check", "Check therapy scripts: report every error and warning, summarise each valid one");
  cli->add_option("scripts", options->scripts, "Therapy scripts (.dorsa)")->required();
  cli->add_option("--patient", options->patient,
                  "Patient profile (TOML, docs/patients.md) whose limits apply");
  CLI::Option* linear = cli->add_flag(
      "--linear", options->linear,
      "Judge the joint limits on the linear kinematic map's path (default: the pad-keeping map "
      "that dorsa run tracks)");
  cli->add_option("--kinematics", options->kinematics,
                  "With --linear: the linear map's file, with the joints' mechanical limits "
                  "(default: kinematic-map.toml in the models folder)")
      ->needs(linear);
  cli->footer(
      "Diagnostics go to stderr as path:line:col: error|warning: message, with the source line "
      "and a caret; each valid script gets one summary line on stdout (segments, duration, peak "
      "speed).\nExit status: 0 every script is valid (warnings allowed), 1 a script or the "
      "profile has errors, 2 usage error or a file that cannot be read. See docs/dsl.md.");
  return Command{cli, [options, &context] { return run_check(*options, context); }};
}

}  // namespace dorsa::app
