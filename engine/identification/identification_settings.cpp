#include "engine/identification/identification_settings.hpp"

#include "dsl/settings/settings_file.hpp"

namespace dorsa::engine {
namespace {

using settings::Range;

Result<IdentificationSettings> read(settings::SettingsFile file) {
  IdentificationSettings s;
  if (file.parsed())
    file.read(
        file.root(), "",
        {settings::table(
            "identification",
            {settings::real("forgetting_rate_per_s", s.forgetting_rate_per_s,
                            Range::closed(0.001, 10.0), "1/s")
                 .optional(),
             settings::real("filter_cutoff_Hz", s.filter_cutoff_Hz, Range::closed(0.1, 10.0), "Hz")
                 .optional(),
             settings::real("min_excursion_deg", s.min_excursion_deg, Range::closed(0.5, 60.0),
                            "deg")
                 .optional(),
             settings::real("min_resistance_N_m", s.min_resistance_N_m, Range::closed(0.0, 20.0),
                            "N·m")
                 .optional(),
             settings::real("prior_sigma", s.prior_sigma, Range::closed(1.0, 1e4)).optional()})});
  if (!file.ok()) return Result<IdentificationSettings>::failure(file.take_diagnostics());
  return Result<IdentificationSettings>::success(s, file.take_diagnostics());
}

}  // namespace

Result<IdentificationSettings> parse_identification_settings(std::string_view toml_text,
                                                             std::string_view path) {
  return read(settings::SettingsFile::parse(toml_text, path));
}

Result<IdentificationSettings> load_identification_settings(const std::filesystem::path& file) {
  return read(settings::SettingsFile::read(file));
}

}  // namespace dorsa::engine
