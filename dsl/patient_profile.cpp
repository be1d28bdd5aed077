#include "dsl/patient_profile.hpp"

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "dsl/language_limits.hpp"
#include "dsl/plan/pads.hpp"
#include "dsl/plan/posture.hpp"
#include "dsl/reporter.hpp"
#include "dsl/source_text.hpp"
#include "dsl/suggest.hpp"
#include "dsl/wording.hpp"

namespace dorsa::dsl {
namespace {

struct MaximumKey {
  std::string_view key;
  TrunkAxis axis;
  bool positive;
  std::string_view words;
};

constexpr std::array<MaximumKey, 6> kMaximumKeys{{
    {"flexion_deg", TrunkAxis::sagittal, true, "flexion"},
    {"extension_deg", TrunkAxis::sagittal, false, "extension"},
    {"side_flexion_left_deg", TrunkAxis::frontal, true, "side flexion to the left"},
    {"side_flexion_right_deg", TrunkAxis::frontal, false, "side flexion to the right"},
    {"rotation_left_deg", TrunkAxis::transverse, true, "rotation to the left"},
    {"rotation_right_deg", TrunkAxis::transverse, false, "rotation to the right"},
}};

class ProfileReader {
 public:
  ProfileReader(std::string_view text, std::string_view path)
      : source_(text), reporter_(source_, path) {}

  Result<PatientProfile> read() {
    PatientProfile profile;
    profile.profile_path = reporter_.path();
    if (source_.text().size() > kMaxProfileBytes) {
      reporter_.add(reporter_.about_file(
          Severity::error, fmt::format("the file is too large for a patient profile (at most {} "
                                       "KiB)",
                                       kMaxProfileBytes >> 10)));
      return Result<PatientProfile>::failure(reporter_.take());
    }
    toml::table root;
    try {
      root = toml::parse(source_.text(), reporter_.path());
    } catch (const toml::parse_error& e) {
      reporter_.error(offset_of(e.source().begin), 1,
                      fmt::format("not valid TOML: {}", std::string(e.description())));
      return Result<PatientProfile>::failure(reporter_.take());
    }

    for (auto&& [key, node] : root) {
      const std::string_view k = key.str();
      if (k == "id") {
        profile.id = string(node, "id").value_or("");
        if (!profile.id.empty() && !is_safe_patient_id(profile.id))
          error(node, fmt::format("the id names the folder of the patient's sessions: use at most "
                                  "{} letters, digits, `_`, `-` and `.`, not starting with `.` or "
                                  "`-`",
                                  kMaxPatientIdLength));
        else if (profile.id.empty() && node.is_string())
          error(node, "the id is empty");
        has_id_ = true;
      } else if (k == "name") {
        profile.name = string(node, "name").value_or("");
      } else if (k == "notes") {
        string(node, "notes");
      } else if (k == "born_year") {
        year(node);  // shown by reports (app/report_inputs.hpp reads it); checked here
      } else if (k == "height_m") {
        profile.height_m = bounded(node, "height_m", "height", kMinHeight_m, kMaxHeight_m, "m");
      } else if (k == "mass_kg") {
        profile.mass_kg = bounded(node, "mass_kg", "mass", kMinMass_kg, kMaxMass_kg, "kg");
      } else if (k == "speed_limit_deg_s") {
        profile.speed_limit_deg_s = limit(node, k, "speed limit", kMaxSpeedLimit_deg_s, "deg/s",
                                          "the most the orthosis may move at");
      } else if (k == "force_limit_N") {
        profile.force_limit_N = limit(node, k, "force limit", lowest_iso_ceiling(), "N",
                                      "the lowest ISO/TS 15066 quasi-static limit of the regions "
                                      "the pads press (abdomen)");
      } else if (k == "maxima") {
        maxima(node, profile.maxima);
      } else {
        unknown(key, {"id", "name", "notes", "born_year", "height_m", "mass_kg",
                      "speed_limit_deg_s", "force_limit_N", "maxima"});
      }
    }
    if (!has_id_)
      reporter_.add(reporter_.about_file(
          Severity::error, "missing `id`: a profile names its patient, e.g. `id = \"p0042\"`"));
    if (profile.name.empty()) profile.name = profile.id;
    if (reporter_.has_errors()) return Result<PatientProfile>::failure(reporter_.take());
    return Result<PatientProfile>::success(std::move(profile), reporter_.take());
  }

 private:
  static double lowest_iso_ceiling() {
    double lowest = iso_ts_15066_quasi_static_N(pad_region(0));
    for (std::size_t pad = 1; pad < kPadCount; ++pad)
      lowest = std::min(lowest, iso_ts_15066_quasi_static_N(pad_region(pad)));
    return lowest;
  }

  std::size_t offset_of(const toml::source_position& position) const {
    if (position.line == 0 || position.line > source_.line_count()) return source_.text().size();
    std::size_t offset = source_.line_start(position.line);
    const std::string_view line = source_.line(position.line);
    const std::size_t end = offset + line.size();
    for (toml::source_index column = 1; column < position.column && offset < end; ++column)
      offset += decode_utf8(source_.text(), offset).length;
    return offset;
  }

  void error(const toml::node& node, std::string message) {
    const std::size_t begin = offset_of(node.source().begin);
    const std::size_t end = offset_of(node.source().end);
    reporter_.error(begin, end > begin ? end - begin : 1, std::move(message));
  }

  void unknown(const toml::key& key, std::initializer_list<std::string_view> known) {
    const std::size_t begin = offset_of(key.source().begin);
    const auto suggestion = closest_word(key.str(), known);
    reporter_.error(
        begin, key.str().size(),
        fmt::format("unknown key `{}`{}", key.str(),
                    suggestion ? fmt::format("; did you mean `{}`?", *suggestion) : std::string{}));
  }

  std::optional<std::string> string(const toml::node& node, std::string_view key) {
    if (const auto* s = node.as_string()) {
      const std::string& value = s->get();
      for (const char c : value) {
        if (static_cast<unsigned char>(c) < 0x20) {
          error(node, fmt::format("`{}` contains a control character", key));
          return std::nullopt;
        }
      }
      return value;
    }
    error(node, fmt::format("`{}` must be a string in double quotes", key));
    return std::nullopt;
  }

  std::optional<double> number(const toml::node& node, std::string_view key,
                               std::string_view unit) {
    if (node.is_integer() || node.is_floating_point()) {
      const double value = node.value<double>().value_or(NAN);
      if (std::isfinite(value)) return value;
    }
    error(node, fmt::format("`{}` must be a number ({})", key, unit));
    return std::nullopt;
  }

  /// Plausible years of birth (a typo guard; reports show the year as written).
  static constexpr std::int64_t kMinBornYear = 1900, kMaxBornYear = 2100;

  std::optional<int> year(const toml::node& node) {
    const auto* integer = node.as_integer();
    if (integer == nullptr) {
      error(node, "`born_year` must be a whole year, e.g. `born_year = 1961`");
      return std::nullopt;
    }
    const std::int64_t value = integer->get();
    if (value < kMinBornYear || value > kMaxBornYear) {
      error(node, fmt::format("a year of birth of {} is implausible: it must be between {} and {}",
                              value, kMinBornYear, kMaxBornYear));
      return std::nullopt;
    }
    return static_cast<int>(value);
  }

  std::optional<double> bounded(const toml::node& node, std::string_view key, std::string_view what,
                                double low, double high, std::string_view unit) {
    const auto value = number(node, key, unit);
    if (!value) return std::nullopt;
    if (*value < low || *value > high) {
      error(node, fmt::format("a {} of {} {} is implausible: it must be between {} and {} {}", what,
                              format_number(*value, 3), unit, format_number(low),
                              format_number(high), unit));
      return std::nullopt;
    }
    return value;
  }

  std::optional<double> limit(const toml::node& node, std::string_view key, std::string_view what,
                              double ceiling, std::string_view unit,
                              std::string_view ceiling_words) {
    const auto value = number(node, key, unit);
    if (!value) return std::nullopt;
    if (*value <= 0.0) {
      error(node, fmt::format("a {} must be above 0 {}", what, unit));
      return std::nullopt;
    }
    if (*value > ceiling) {
      error(node, fmt::format("a {} of {} {} is above {}, {} {}", what, format_number(*value, 3),
                              unit, ceiling_words, format_number(ceiling), unit));
      return std::nullopt;
    }
    return value;
  }

  void maxima(const toml::node& node, PostureMaxima& maxima) {
    const toml::table* table = node.as_table();
    if (table == nullptr) {
      error(node, "`maxima` must be a table: `[maxima]` followed by `flexion_deg = 45`, …");
      return;
    }
    for (auto&& [key, value] : *table) {
      const MaximumKey* known = nullptr;
      for (const MaximumKey& m : kMaximumKeys)
        if (m.key == key.str()) known = &m;
      if (known == nullptr) {
        unknown(key, {"flexion_deg", "extension_deg", "side_flexion_left_deg",
                      "side_flexion_right_deg", "rotation_left_deg", "rotation_right_deg"});
        continue;
      }
      const auto degrees = number(value, known->key, "degrees");
      if (!degrees) continue;
      AxisMaxima& axis = maxima[static_cast<std::size_t>(known->axis)];
      const AxisMaxima& clinical = kClinicalMaxima[static_cast<std::size_t>(known->axis)];
      const double ceiling = known->positive ? clinical.positive_deg : clinical.negative_deg;
      if (*degrees <= 0.0) {
        error(value, fmt::format("a maximum must be above 0\u00B0; to keep {} out of this "
                                 "patient's therapies, do not write it in their scripts",
                                 known->words));
      } else if (*degrees > ceiling) {
        error(value, fmt::format("{} of {}\u00B0 is beyond the clinical maximum of {}\u00B0",
                                 known->words, format_number(*degrees, 3), format_number(ceiling)));
      } else {
        (known->positive ? axis.positive_deg : axis.negative_deg) = *degrees;
      }
    }
  }

  SourceText source_;
  Reporter reporter_;
  bool has_id_ = false;
};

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
  return ProfileReader(toml_text, path).read();
}

}  // namespace dorsa::dsl
