// A patient's profile: the TOML file a clinician keeps for each patient (docs/patients.md), read
// into the PatientProfile of dsl/plan/patient.hpp with every mistake a diagnostic.
#pragma once

#include <cstddef>
#include <string_view>

#include "dsl/plan/diagnostic.hpp"
#include "dsl/plan/patient.hpp"

namespace dorsa::dsl {

/// Larger profiles are refused (a profile is a few hundred bytes).
inline constexpr std::size_t kMaxProfileBytes = 1u << 20;
/// Longest patient id; it names the folder of the patient's sessions.
inline constexpr std::size_t kMaxPatientIdLength = 64;

/// Plausible bounds of a patient's body, to catch unit slips (cm for m, g for kg).
inline constexpr double kMinHeight_m = 0.5, kMaxHeight_m = 2.5;
inline constexpr double kMinMass_kg = 10.0, kMaxMass_kg = 400.0;
/// Plausible years of birth (a typo guard; reports show the year as written).
inline constexpr int kMinBornYear = 1900, kMaxBornYear = 2100;

/// Reads a patient profile. `path` names the file in diagnostics and is kept in the profile.
Result<PatientProfile> load_patient_profile(std::string_view toml_text, std::string_view path);

/// True for ids that are safe as a folder name: [A-Za-z0-9_.-], not starting with `.` or `-`,
/// at most kMaxPatientIdLength characters.
bool is_safe_patient_id(std::string_view id);

}  // namespace dorsa::dsl
