#include "engine/force/force_settings.hpp"

#include <string>

#include <fmt/format.h>

#include "dsl/settings/settings_file.hpp"

namespace dorsa::engine {
namespace {

using settings::Range;

Result<ForceSettings> read(settings::SettingsFile file) {
  ForceSettings s;
  if (file.parsed()) {
    file.read(
        file.root(), "",
        {settings::table(
            "force",
            {settings::boolean("yield", s.yield).optional(),
             settings::real("yield_fraction", s.yield_fraction, Range::closed(0.1, 1.0)).optional(),
             settings::real("stall_fraction", s.stall_fraction, Range::closed(0.1, 1.5)).optional(),
             settings::real("inertia_N_m_s2_per_deg", s.inertia_N_m_s2_per_deg,
                            Range::closed(0.0, 10.0), "N·m·s²/deg")
                 .optional(),
             settings::real("damping_N_m_s_per_deg", s.damping_N_m_s_per_deg,
                            Range::closed(0.001, 100.0), "N·m·s/deg")
                 .optional(),
             settings::real("stiffness_N_m_per_deg", s.stiffness_N_m_per_deg,
                            Range::closed(0.0, 100.0), "N·m/deg")
                 .optional(),
             settings::real("max_yield_deg", s.max_yield_deg, Range::closed(0.0, 60.0), "deg")
                 .optional(),
             settings::real("abandon_after_s", s.abandon_after_s, Range::closed(0.1, 120.0), "s")
                 .optional(),
             settings::real("return_speed_fraction", s.return_speed_fraction,
                            Range::closed(0.05, 1.0))
                 .optional(),
             settings::real("min_return_s", s.min_return_s, Range::closed(0.5, 60.0), "s")
                 .optional()})});
    if (file.ok() && s.stall_fraction <= s.yield_fraction) {
      const std::string text = fmt::format(
          "`stall_fraction` in [force] = {} must be above `yield_fraction` = {}: plan time slows "
          "between the two",
          s.stall_fraction, s.yield_fraction);
      const toml::node* at = file.root().at_path("force.stall_fraction").node();
      if (at == nullptr) at = file.root().at_path("force.yield_fraction").node();
      if (at != nullptr)
        file.error(*at, text);
      else
        file.error_about_file(text);
    }
  }
  if (!file.ok()) return Result<ForceSettings>::failure(file.take_diagnostics());
  return Result<ForceSettings>::success(s, file.take_diagnostics());
}

}  // namespace

Result<ForceSettings> parse_force_settings(std::string_view toml_text, std::string_view path) {
  return read(settings::SettingsFile::parse(toml_text, path));
}

Result<ForceSettings> load_force_settings(const std::filesystem::path& file) {
  return read(settings::SettingsFile::read(file));
}

}  // namespace dorsa::engine
