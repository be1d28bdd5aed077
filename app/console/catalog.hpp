// What the patients and therapies screens show: the profiles and scripts of a folder, a script
// checked with its diagnostics as `dorsa check` prints them, and a preview of its plan. Pure
// (files in, text and numbers out), so that tests read it without a terminal.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/patient.hpp"
#include "dsl/plan/plan.hpp"

namespace dorsa::app::console {

struct PatientEntry {
  std::filesystem::path path;
  std::optional<PatientProfile> profile;  ///< absent when the file has errors
  std::string problem;                    ///< its diagnostics (or why it could not be read)
  std::vector<std::string> limits;  ///< "flexion ≤ 30°, extension ≤ 15°", speed, force, …
};

/// A profile's limits as the patients screen lists them.
std::vector<std::string> patient_limits(const PatientProfile& profile, bool unicode);

/// Every *.toml of `folder`, by file name; a file with errors is listed with them.
std::vector<PatientEntry> load_patients(const std::filesystem::path& folder, bool unicode);

/// Every *.dorsa of `folder`, by file name.
std::vector<std::filesystem::path> list_therapies(const std::filesystem::path& folder);

struct SegmentLine {
  std::string text;  ///< "3  hold 3.0 s at flexion 40°"
  double duration_s = 0.0;
  double peak_speed_deg_s = 0.0;  ///< fastest axis of the segment
};

struct PlanPreview {
  double duration_s = 0.0;
  double peak_speed_deg_s = 0.0;
  std::array<std::vector<double>, 3> axes_deg;  ///< trunk axes at `samples` evenly spaced times
  std::vector<SegmentLine> segments;
};

/// The planned trunk posture at plan time t (eq. 24–28 corrected, as the references follow it).
TrunkPosture planned_posture(const Plan& plan, double t_s);

PlanPreview preview_plan(const Plan& plan, int samples, bool unicode);

struct TherapyCheck {
  bool readable = false;
  bool ok = false;
  std::string diagnostics;  ///< every error and warning, rendered as `dorsa check` does
  std::string summary;      ///< dsl::summary_line when valid
  std::optional<Plan> plan;
};

/// Checks a script as `dorsa check --patient` would (the joints' limits from `map` if given);
/// diagnostics and summary name the script by its file name.
TherapyCheck check_therapy(const std::filesystem::path& script, const PatientProfile* patient,
                           const KinematicMap* map);

}  // namespace dorsa::app::console
