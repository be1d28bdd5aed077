#include "dsl/patient_profile.hpp"

#include <algorithm>
#include <array>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "dsl/language_limits.hpp"
#include "dsl/plan/pads.hpp"
#include "dsl/plan/posture.hpp"
#include "dsl/settings/settings_file.hpp"

namespace dorsa::dsl {
namespace {

using settings::Range;

struct MaximumKey {
  std::string_view key;
  TrunkAxis axis;
  bool positive;
  std::string_view why;  ///< after the range: what the ceiling is and how to leave a movement out
};

constexpr std::array<MaximumKey, 6> kMaximumKeys{{
    {"flexion_deg", TrunkAxis::sagittal, true,
     "at most the clinical maximum of flexion; to keep flexion out of this patient's "
     "therapies, do not write it in their scripts"},
    {"extension_deg", TrunkAxis::sagittal, false,
     "at most the clinical maximum of extension; to keep extension out of this "
     "patient's therapies, do not write it in their scripts"},
    {"side_flexion_left_deg", TrunkAxis::frontal, true,
     "at most the clinical maximum of side flexion to the left; to keep it out of "
     "this patient's therapies, do not write it in their scripts"},
    {"side_flexion_right_deg", TrunkAxis::frontal, false,
     "at most the clinical maximum of side flexion to the right; to keep it out of "
     "this patient's therapies, do not write it in their scripts"},
    {"rotation_left_deg", TrunkAxis::transverse, true,
     "at most the clinical maximum of rotation to the left; to keep it out of this "
     "patient's therapies, do not write it in their scripts"},
    {"rotation_right_deg", TrunkAxis::transverse, false,
     "at most the clinical maximum of rotation to the right; to keep it out of this "
     "patient's therapies, do not write it in their scripts"},
}};

double lowest_iso_ceiling() {
  double lowest = iso_ts_15066_quasi_static_N(pad_region(0));
  for (std::size_t pad = 1; pad < kPadCount; ++pad)
    lowest = std::min(lowest, iso_ts_15066_quasi_static_N(pad_region(pad)));
  return lowest;
}

Result<PatientProfile> read_profile(settings::SettingsFile f) {
  PatientProfile profile;
  profile.profile_path = f.path();
  if (!f.parsed()) return Result<PatientProfile>::failure(f.take_diagnostics());
  std::string notes;
  bool has_id = false, has_born_year = false;
  int born_year = 0;
  settings::Fields maxima;
  for (const MaximumKey& m : kMaximumKeys) {
    AxisMaxima& axis = profile.maxima[static_cast<std::size_t>(m.axis)];
    const AxisMaxima& clinical = kClinicalMaxima[static_cast<std::size_t>(m.axis)];
    maxima.push_back(
        settings::real(
            m.key, m.positive ? axis.positive_deg : axis.negative_deg,
            Range::above(0.0, m.positive ? clinical.positive_deg : clinical.negative_deg), "deg")
            .because(m.why)
            .optional());
  }
  f.read(
      f.root(), "",
      {settings::string("id", profile.id)
           .because("a profile names its patient, e.g. `id = \"p0042\"`")
           .seen(has_id),
       settings::string("name", profile.name).optional(),
       settings::string("notes", notes).optional(),
       settings::integer("born_year", born_year, Range::closed(kMinBornYear, kMaxBornYear))
           .because("not a plausible year of birth (a whole year, e.g. `born_year = 1961`)")
           .seen(has_born_year)
           .optional(),
       settings::real("height_m", profile.height_m, Range::closed(kMinHeight_m, kMaxHeight_m), "m")
           .because("not a plausible height (cm for m?)")
           .optional(),
       settings::real("mass_kg", profile.mass_kg, Range::closed(kMinMass_kg, kMaxMass_kg), "kg")
           .because("not a plausible mass (g for kg?)")
           .optional(),
       settings::real("speed_limit_deg_s", profile.speed_limit_deg_s,
                      Range::above(0.0, kMaxSpeedLimit_deg_s), "deg/s")
           .because("at most what the orthosis may move at")
           .optional(),
       settings::real("force_limit_N", profile.force_limit_N,
                      Range::above(0.0, lowest_iso_ceiling()), "N")
           .because("at most the lowest ISO/TS 15066 quasi-static limit of the "
                    "regions the pads press (abdomen)")
           .optional(),
       settings::table("maxima", maxima).optional()});
  if (has_id) {
    const toml::node& id = *f.root().get("id");
    if (id.is_string() && profile.id.empty())
      f.error(id, "the id is empty");
    else if (id.is_string() && !is_safe_patient_id(profile.id))
      f.error(id, fmt::format("the id names the folder of the patient's sessions: use at most {} "
                              "letters, digits, `_`, `-` and `.`, not starting with `.` or `-`",
                              kMaxPatientIdLength));
  }
  if (has_born_year) profile.born_year = born_year;
  if (profile.name.empty()) profile.name = profile.id;
  if (!f.ok()) return Result<PatientProfile>::failure(f.take_diagnostics());
  return Result<PatientProfile>::success(std::move(profile), f.take_diagnostics());
}

}  // namespace

bool is_safe_patient_id(std::string_view id) {
  if (id.empty() || id.size() > kMaxPatientIdLength || id.front() == '.' || id.front() == '-')
    return false;
  for (const char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

Result<PatientProfile> load_patient_profile(std::string_view toml_text, std::string_view path) {
  return read_profile(settings::SettingsFile::parse(toml_text, path, kMaxProfileBytes));
}

}  // namespace dorsa::dsl
