// The clinical report of a session as one self-contained HTML file (docs/reports.md): nothing is
// fetched from a network, styles are inline, the plots are SVG drawn by gnuplot (its svg
// terminal, run as a process) and inlined; it reads on screen and prints on A4. Also the same
// page printed to PDF by headless Chromium, and the patient's progress over sessions.
#pragma once

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sessions/clinical.hpp"
#include "sessions/metrics.hpp"
#include "sessions/posix_file.hpp"
#include "sessions/session_reader.hpp"

namespace dorsa::sessions {

/// What the registry knows of the patient (the manifest keeps only the id).
struct PatientDisplay {
  std::string id;
  std::string name;  ///< empty: not in the registry
  std::optional<int> born_year;
};

struct RenderOptions {
  std::string gnuplot = "gnuplot";         ///< program, found on PATH ($DORSA_GNUPLOT overrides)
  std::string chromium = "chromium";       ///< program for PDF ($DORSA_CHROMIUM overrides)
  std::chrono::milliseconds limit{60000};  ///< for each helper process
  std::string software_version;
};

/// RenderOptions with the environment's overrides applied.
RenderOptions render_options_from_environment(std::string software_version);

/// Escapes text for HTML (& < > " ').
std::string html_escape(std::string_view text);

Status session_html(const Session& session, const Metrics& metrics, const ClinicalSummary& clinical,
                    const PatientDisplay& patient, const RenderOptions& options, std::string& html);

/// One session of a patient, as `dorsa progress` lists it.
struct ProgressEntry {
  std::string session;  ///< PATIENT/NAME
  std::string start_utc, therapy, outcome;
  std::string problem;  ///< a damaged session: why (listed, not dropped)
  std::optional<double> duration_s;
  std::optional<RangeFigures> range;
  std::uint32_t force_holds = 0, abandoned = 0;
  nlohmann::json identified_stiffness;
  std::optional<double> rms_error_deg, max_abs_error_deg;
};

nlohmann::json progress_json(const PatientDisplay& patient, const std::vector<ProgressEntry>& rows);
std::string progress_text(const PatientDisplay& patient, const std::vector<ProgressEntry>& rows);
Status progress_html(const PatientDisplay& patient, const std::vector<ProgressEntry>& rows,
                     const RenderOptions& options, std::string& html);

/// Prints `html_file` to `pdf` (A4) with headless Chromium, offline.
Status html_to_pdf(const std::filesystem::path& html_file, const std::filesystem::path& pdf,
                   const RenderOptions& options);

}  // namespace dorsa::sessions
