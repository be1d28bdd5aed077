#include "engine/safety/safety_settings.hpp"

#include <string>

#include <fmt/format.h>

#include "dsl/settings/settings_file.hpp"

namespace dorsa::engine {
namespace {

using settings::Range;

Result<SafetySettings> read(settings::SettingsFile file) {
  SafetySettings s;
  if (file.parsed()) {
    // Every threshold optional: the defaults of SafetySettings stand for an absent one.
    file.read(
        file.root(), "",
        {settings::table(
            "safety",
            {settings::real("max_tracking_error_deg", s.max_tracking_error_deg,
                            Range::closed(0.1, 45.0), "deg")
                 .optional(),
             settings::real("force_hold_fraction", s.force_hold_fraction, Range::closed(0.1, 1.0))
                 .optional(),
             settings::real("force_resume_fraction", s.force_resume_fraction,
                            Range::closed(0.05, 1.0))
                 .optional(),
             settings::real("force_stop_fraction", s.force_stop_fraction, Range::closed(1.0, 2.0))
                 .optional(),
             settings::real("max_force_hold_s", s.max_force_hold_s, Range::closed(0.0, 120.0), "s")
                 .optional(),
             settings::real("joint_limit_margin_deg", s.joint_limit_margin_deg,
                            Range::closed(0.0, 10.0), "deg")
                 .optional(),
             settings::integer("max_stale_frames", s.max_stale_frames, Range::closed(1, 100),
                               "ticks")
                 .optional()})});
    if (file.ok() && s.force_resume_fraction >= s.force_hold_fraction) {
      if (const toml::node* resume = file.root().at_path("safety.force_resume_fraction").node())
        file.error(*resume, fmt::format("`force_resume_fraction` in [safety] = {} must be below "
                                        "`force_hold_fraction` = {}: a hold needs hysteresis",
                                        s.force_resume_fraction, s.force_hold_fraction));
      else
        file.error_about_file(
            fmt::format("`force_hold_fraction` in [safety] = {} must be above the default "
                        "`force_resume_fraction` = {}: a hold needs hysteresis; set both",
                        s.force_hold_fraction, s.force_resume_fraction));
    }
  }
  if (!file.ok()) return Result<SafetySettings>::failure(file.take_diagnostics());
  return Result<SafetySettings>::success(s, file.take_diagnostics());
}

}  // namespace

Result<SafetySettings> parse_safety_settings(std::string_view toml_text, std::string_view path) {
  return read(settings::SettingsFile::parse(toml_text, path));
}

Result<SafetySettings> load_safety_settings(const std::filesystem::path& file) {
  return read(settings::SettingsFile::read(file));
}

}  // namespace dorsa::engine
