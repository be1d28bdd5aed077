// dorsa progress PATIENT [--json] [--html OUT] [--pdf OUT] [--sessions DIR]: every session of one
// patient, oldest first, with the range of motion reached per direction, the highest force,
// force holds and abandoned movements, the identified stiffness and the tracking error; sessions
// that did not complete are listed with their outcome, damaged ones with why.
#include <algorithm>
#include <memory>
#include <ostream>
#include <string>

#include "app/command.hpp"
#include "app/exit_codes.hpp"
#include "app/inputs.hpp"
#include "app/registry_commands.hpp"
#include "app/report_inputs.hpp"
#include "dsl/patient_profile.hpp"
#include "sessions/clinical.hpp"
#include "sessions/html_report.hpp"
#include "sessions/progress.hpp"
#include "sessions/session_paths.hpp"
#include "sessions/session_reader.hpp"

namespace dorsa::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct ProgressOptions {
  std::string patient;
  std::string sessions_root;
  std::string html, pdf;
  bool json = false;
};

int run_progress(const ProgressOptions& options, const Context& context) {
  std::string id = options.patient;
  if (id.find('/') != std::string::npos || id.ends_with(".toml")) {
    const std::optional<std::string> text =
        read_or_complain(id, dsl::kMaxProfileBytes, *context.err);
    if (!text) return kExitUsage;
    Result<PatientProfile> profile = dsl::load_patient_profile(*text, id);
    dsl::render(*context.err, profile.diagnostics, *text);
    if (!profile.ok()) return kExitInvalidInput;
    id = profile.value->id;
  }
  const fs::path root = sessions_root(options.sessions_root);
  if (root.empty()) {
    *context.err << "dorsa: no sessions folder: set DORSA_HOME or HOME, or give --sessions\n";
    return kExitUsage;
  }
  const sessions::PatientDisplay patient = patient_display(id);
  const std::string folder_name = sessions::patient_folder_name(id);
  const fs::path folder = root / folder_name;
  std::error_code ec;
  if (!fs::is_directory(folder, ec) && patient.name.empty()) {
    *context.err << "dorsa: no patient '" << id
                 << "': neither in the registry nor with sessions in " << root.string() << '\n';
    return kExitUsage;
  }
  std::vector<sessions::ProgressEntry> rows;
  if (const sessions::Status s = sessions::patient_progress(root, id, rows); !s.ok()) {
    *context.err << "dorsa: " << s.error << '\n';
    return kExitUsage;
  }

  if (!options.html.empty() || !options.pdf.empty()) {
    const sessions::RenderOptions render = sessions::render_options_from_environment(DORSA_VERSION);
    std::string html;
    if (const sessions::Status s = sessions::progress_html(patient, rows, render, html); !s.ok()) {
      *context.err << "dorsa: " << s.error << '\n';
      return kExitUsage;
    }
    if (!write_output(options.html, options.pdf, html, render, *context.err)) return kExitUsage;
  }
  if (options.json)
    *context.out << sessions::progress_json(patient, rows).dump(2) << '\n';
  else if (options.html.empty() && options.pdf.empty())
    *context.out << sessions::progress_text(patient, rows);
  context.out->flush();
  return kExitOk;
}

}  // namespace

Command add_progress_command(CLI::App& parent, const Context& context) {
  auto options = std::make_shared<ProgressOptions>();
  CLI::App* cli = parent.add_subcommand(
      "progress", "A patient's sessions over time: range of motion, forces, holds, tracking");
  cli->add_option("patient", options->patient,
                  "Patient id (of the registry or of their sessions), or a profile file")
      ->required();
  cli->add_flag("--json", options->json, "Print one JSON object instead of a table");
  cli->add_option("--html", options->html, "Write a self-contained HTML page with trend plots");
  cli->add_option("--pdf", options->pdf, "Write the same page as PDF (A4), by headless Chromium");
  cli->add_option("--sessions", options->sessions_root,
                  "Sessions folder (default: $DORSA_HOME/sessions, else "
                  "~/.local/share/dorsa/sessions)");
  cli->footer(
      "One row per session, oldest first; interrupted or stopped sessions are shown with their "
      "outcome, damaged folders with why (docs/reports.md).\n"
      "Exit status: 0 done, 1 an invalid profile, 2 an unknown patient, an unreadable folder or "
      "a missing helper program.");
  return Command{cli, [options, &context] { return run_progress(*options, context); }};
}

}  // namespace dorsa::app
