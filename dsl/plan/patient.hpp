// A patient's own limits, from the TOML profile a clinician keeps for them.
#pragma once

#include <optional>
#include <string>

#include "dsl/plan/posture.hpp"

namespace dorsa {

struct PatientProfile {
  std::string id;            ///< folder name of the patient's sessions; [A-Za-z0-9_.-]+
  std::string name;          ///< for display only
  std::string profile_path;  ///< where the profile was read from
  PostureMaxima maxima = kClinicalMaxima;   ///< never above kClinicalMaxima
  std::optional<double> speed_limit_deg_s;  ///< lowers the default and any script's limit
  std::optional<double> force_limit_N;      ///< used where the script sets none
  std::optional<double> height_m;
  std::optional<double> mass_kg;
  std::optional<int> born_year;  ///< shown by the clinical reports, checked for plausibility
};

}  // namespace dorsa
