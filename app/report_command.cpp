// dorsa report SESSION [--json] [--html OUT] [--pdf OUT] [--settle S] [--sessions DIR]: one
// recorded session for the clinician first (range of motion, repetitions, forces, events:
// sessions/clinical.hpp) and for the engineer after (sessions/metrics.hpp), as text, one JSON
// object, a self-contained HTML page or its PDF.
#include <cmath>
#include <memory>
#include <ostream>
#include <string>

#include "app/command.hpp"
#include "app/exit_codes.hpp"
#include "app/inputs.hpp"
#include "app/report_inputs.hpp"
#include "sessions/clinical.hpp"
#include "sessions/html_report.hpp"
#include "sessions/metrics.hpp"
#include "sessions/report.hpp"
#include "sessions/report_keys.hpp"
#include "sessions/session_paths.hpp"
#include "sessions/session_reader.hpp"

namespace dorsa::app {
namespace {

struct ReportOptions {
  std::string session;
  std::string sessions_root;
  bool json = false;
  std::string html, pdf;
  double settle_s = sessions::MetricsOptions{}.settle_s;
};

int run_report(const ReportOptions& options, const Context& context) {
  Loaded<sessions::Session> opened =
      open_session(options.session, options.sessions_root, *context.err);
  if (!opened) return opened.exit_code;
  const sessions::Session& session = *opened.value;
  sessions::MetricsOptions metrics_options;
  metrics_options.settle_s = options.settle_s;
  const ReplayedPlan plan = replay_plan(session);
  // One pass over the telemetry for both halves of the report.
  sessions::MetricsAccumulator accumulator{session.telemetry().schema(),
                                           session.telemetry().control_period_s(), metrics_options};
  sessions::ClinicalOptions clinical_options;
  clinical_options.metrics = &accumulator;
  sessions::ClinicalSummary clinical =
      sessions::clinical_summary(session, plan.plan ? &*plan.plan : nullptr, clinical_options);
  clinical.plan_problem = plan.problem;
  const sessions::Metrics metrics = accumulator.result();
  const sessions::PatientDisplay patient = patient_display(session);

  if (!options.html.empty() || !options.pdf.empty()) {
    const sessions::RenderOptions render = sessions::render_options_from_environment(DORSA_VERSION);
    std::string html;
    if (const sessions::Status s =
            sessions::session_html(session, metrics, clinical, patient, render, html);
        !s.ok()) {
      *context.err << "dorsa: " << s.error << '\n';
      return kExitUsage;
    }
    if (!write_output(options.html, options.pdf, html, render, *context.err)) return kExitUsage;
  }
  if (options.json) {
    nlohmann::json report = sessions::report_json(session, metrics);
    report[sessions::key::clinical] = sessions::clinical_json(clinical);
    // Eq. 5's K_st per trunk axis (N·m/deg, or null with the reason): a figure of its own at the
    // top, for tools as for the clinician's text (docs/force.md, "Identification (eq. 5)").
    report[sessions::key::identified_stiffness] = clinical.identified_stiffness;
    report[sessions::key::patient_name] =
        patient.name.empty() ? nlohmann::json(nullptr) : nlohmann::json(patient.name);
    *context.out << report.dump(2) << '\n';
  } else if (options.html.empty() && options.pdf.empty()) {
    *context.out << "Patient   " << patient.id
                 << (patient.name.empty() ? std::string{} : " (" + patient.name + ")") << "\n\n"
                 << sessions::clinical_text(clinical) << "\n"
                 << "For the engineer\n----------------\n"
                 << sessions::report_text(session, metrics);
  }
  context.out->flush();
  return kExitOk;
}

}  // namespace

Command add_report_command(CLI::App& parent, const Context& context) {
  auto options = std::make_shared<ReportOptions>();
  CLI::App* cli = parent.add_subcommand(
      "report",
      "Summarise a recorded session: tracking errors, eq. 31, time to the 0.25 deg "
      "band, chattering in holds, pad forces, the trunk against the plan");
  cli->add_option(
         "session", options->session,
         "Session folder, or its path under the sessions folder (PATIENT/DATE-TIME-SCRIPT)")
      ->required();
  cli->add_flag("--json", options->json, "Print one JSON object instead of text");
  cli->add_option(
      "--html", options->html,
      "Write the clinical report as one self-contained HTML page (screen and A4 print)");
  cli->add_option("--pdf", options->pdf,
                  "Write the same report as PDF (A4), printed by headless Chromium");
  cli->add_option("--settle", options->settle_s,
                  "Start of the settled window, seconds after the therapy starts (default 5)")
      ->check(CLI::NonNegativeNumber);
  cli->add_option("--sessions", options->sessions_root,
                  "Sessions folder (default: $DORSA_HOME/sessions, else "
                  "~/.local/share/dorsa/sessions)");
  cli->footer(
      "Figures are defined in docs/sessions.md. The settled window holds the records with "
      "t >= --settle in mode run. A session whose writer died is marked interrupted.\n"
      "--html and --pdf draw their plots with gnuplot and print with chromium (docs/reports.md); "
      "both files are 0600.\n"
      "Exit status: 0 report printed, 2 bad arguments, a missing helper program or a missing, "
      "unreadable or damaged "
      "session.");
  return Command{cli, [options, &context] { return run_report(*options, context); }};
}

}  // namespace dorsa::app
