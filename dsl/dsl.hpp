// The therapy language: a script's text in, a checked Plan (or the reasons there is none) out.
//
//   const dsl::CheckOptions options{.patient = &profile, .kinematics = &map};
//   const Result<Plan> plan = dsl::check_script(text, "lumbar.dorsa", options);
//   dsl::render(std::cerr, plan.diagnostics, text);
//
// The language is described for its readers, physiotherapists, in docs/dsl.md.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>
#include <string_view>

#include "dsl/patient_profile.hpp"
#include "dsl/plan.hpp"

namespace dorsa::dsl {

struct CheckOptions {
  const PatientProfile* patient = nullptr;   ///< its limits apply (`--patient`)
  const KinematicMap* kinematics = nullptr;  ///< joints' mechanical limits; not checked if null
};

/// Parses and checks a script. `path` names the file in diagnostics and, without a `therapy`
/// line, the plan. Never throws for any input; the diagnostics hold every error and warning.
Result<Plan> check_script(std::string_view source, std::string_view path,
                          const CheckOptions& options = {});

/// Compiler-style: `path:line:col: error: message`, the source line, a caret line under the
/// offending token; then the notes. `source` is the text of the diagnostic's file; notes about
/// other files print without a source line.
void render(std::ostream& out, const Diagnostic& diagnostic, std::string_view source);
/// All of them, reading the source's lines once.
void render(std::ostream& out, const Diagnostics& diagnostics, std::string_view source);

/// `x.dorsa: ok, 54 segments, 9:46 (586.0 s), peak speed 7.52 deg/s, 1 warning`
std::string summary_line(const Plan& plan, std::size_t warnings);

/// Highest speed any trunk axis reaches in the plan, deg/s.
double peak_speed_deg_s(const Plan& plan);

}  // namespace dorsa::dsl
