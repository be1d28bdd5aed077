// dorsa plan FILE --csv OUT [--rate HZ] [--patient P] [--linear [--kinematics FILE]] [--velocity]:
// the joint references a therapy produces, sampled as the control loop will see them — through
// the pad-keeping map `dorsa run` tracks, or the linear map for comparison.
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <system_error>

#include <sys/stat.h>
#include <unistd.h>

#include "app/command.hpp"
#include "app/exit_codes.hpp"
#include "app/inputs.hpp"
#include "dsl/dsl.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"
#include "engine/trajectory/reference_csv.hpp"
#include "engine/trajectory/reference_trajectory.hpp"

namespace dorsa::app {
namespace {

/// Highest --rate: 1 kHz, ten times the control loop; a 2 h therapy is then 7.2 million rows.
constexpr double kMaxRate_hz = 1000.0;

struct PlanOptions {
  std::string script;
  std::string csv;
  double rate_hz = 100.0;
  std::string patient;
  std::string kinematics;
  bool linear = false;
  bool velocity = false;
};

/// Writes the CSV to `path` through a temporary file beside it, renamed into place once complete:
/// a reader never sees half a file, and a failed run leaves none. Private (0600) when it derives
/// from a patient's profile.
int write_csv_file(const std::string& path, const engine::ReferenceTrajectory& reference,
                   const engine::ReferenceCsvOptions& csv, bool is_private, std::ostream& err) {
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  const auto fail = [&](const std::string& reason) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    err << "dorsa: cannot write '" << path << "': " << reason << '\n';
    return kExitUsage;
  };
  {
    const mode_t old_mask = is_private ? ::umask(077) : 0;
    errno = 0;
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    const int open_errno = errno;
    if (is_private) ::umask(old_mask);
    if (!out) return fail(open_errno != 0 ? std::strerror(open_errno) : "cannot create it");
    engine::write_reference_csv(out, reference, csv);
    out.close();
    if (!out) return fail(errno != 0 ? std::strerror(errno) : "write failed");
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) return fail(error.message());
  return kExitOk;
}

int run_plan(const PlanOptions& options, const Context& context) {
  std::ostream& err = *context.err;

  const Loaded<std::optional<PatientProfile>> patient = load_patient(options.patient, err);
  if (!patient) return patient.exit_code;
  // The map `dorsa run` builds its references with (engine/loop/simulation.cpp), so that these are
  // the references the orthosis follows; the checker judges the joint limits on the same path.
  const Loaded<std::unique_ptr<KinematicMap>> map =
      load_kinematic_map(options.linear, options.kinematics, context.models_dir, err);
  if (!map) return map.exit_code;
  const PatientProfile* profile = *patient.value ? &**patient.value : nullptr;
  const Loaded<CheckedScript> script =
      load_script(options.script, dsl::CheckOptions{profile, map.value->get()}, err);
  if (!script) return script.exit_code;

  Result<engine::ReferenceTrajectory> reference =
      engine::ReferenceTrajectory::build(script.value->plan, **map.value);
  dsl::render(err, reference.diagnostics, script.value->text);
  if (!reference.ok()) return kExitInvalidInput;

  const engine::ReferenceCsvOptions csv{options.rate_hz, options.velocity};
  if (options.csv == "-") {
    engine::write_reference_csv(*context.out, *reference.value, csv);
    if (!*context.out) {
      err << "dorsa: cannot write the CSV to standard output\n";
      return kExitUsage;
    }
    return kExitOk;
  }
  return write_csv_file(options.csv, *reference.value, csv, profile != nullptr, err);
}

}  // namespace

Command add_plan_command(CLI::App& parent, const Context& context) {
  auto options = std::make_shared<PlanOptions>();
  CLI::App* cli = parent.add_subcommand(
      "plan", "Write the joint references a therapy script produces, sampled in time, as CSV");
  cli->add_option("script", options->script, "Therapy script (.dorsa)")->required();
  cli->add_option("--csv", options->csv, "Output CSV file, or - for standard output")->required();
  cli->add_option("--rate", options->rate_hz, "Samples per second (default 100, the control rate)")
      ->check(CLI::Range(1e-3, kMaxRate_hz));
  cli->add_option("--patient", options->patient,
                  "Patient profile (TOML, docs/patients.md) whose limits apply");
  CLI::Option* linear = cli->add_flag(
      "--linear", options->linear,
      "Plan with the linear kinematic map, for comparison (default: the pad-keeping map that "
      "dorsa run tracks)");
  cli->add_option("--kinematics", options->kinematics,
                  "With --linear: the linear map's file (default: kinematic-map.toml in the "
                  "models folder)")
      ->needs(linear);
  cli->add_flag("--velocity", options->velocity,
                "Add vel_<axis> and vel_<joint> columns (deg/s) after the angles");
  cli->footer(
      "One row per sample from t = 0 to the end of the therapy inclusive: t (s), the trunk axes "
      "flexion, side_flexion, rotation (deg; + flexion, left, left), then the 23 joints theta11 "
      "... alpha5 (deg): the references dorsa run tracks with the same models (its pad-keeping "
      "map), unless --linear. See docs/references.md.\nExit status: 0 written, 1 the script, "
      "profile "
      "or kinematic map has errors (diagnostics on stderr), 2 usage error or a file that cannot "
      "be read or written.");
  return Command{cli, [options, &context] { return run_plan(*options, context); }};
}

}  // namespace dorsa::app
