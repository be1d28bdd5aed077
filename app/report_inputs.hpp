// What the clinical reports need beyond a session's own files: its script checked again into a
// plan (for movements and repetitions), the patient's name from the registry, and writing the
// HTML and PDF outputs.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>

#include "dsl/plan/plan.hpp"
#include "sessions/html_report.hpp"
#include "sessions/session_reader.hpp"

namespace dorsa::app {

struct ReplayedPlan {
  std::optional<Plan> plan;
  std::string problem;  ///< why there is none
};

/// The script kept in the manifest, checked again without a profile (the profile only refuses;
/// the segments are the script's). Fails clearly when the script no longer checks.
ReplayedPlan replay_plan(const sessions::Session& session);

/// The patient of `id` as the registry knows them (name empty when not registered).
sessions::PatientDisplay patient_display(const std::string& id);
sessions::PatientDisplay patient_display(const sessions::Session& session);

/// Writes `html` to `html_path` (if given) and prints it to `pdf_path` (if given), both 0600.
/// False after a one-line message on err.
bool write_output(const std::string& html_path, const std::string& pdf_path,
                  const std::string& html, const sessions::RenderOptions& render,
                  std::ostream& err);

}  // namespace dorsa::app
