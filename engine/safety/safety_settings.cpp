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
                 .optional(),
             settings::real("speed_window_s", s.speed_window_s, Range::closed(0.01, 0.3), "s")
                 .optional(),
             settings::real("joint_speed_factor", s.joint_speed_factor, Range::closed(1.0, 10.0))
                 .optional(),
             settings::real("joint_speed_margin_deg_s", s.joint_speed_margin_deg_s,
                            Range::closed(0.0, 100.0), "deg/s")
                 .optional(),
             settings::real("trunk_speed_factor", s.trunk_speed_factor, Range::closed(1.0, 10.0))
                 .optional(),
             settings::real("jump_factor", s.jump_factor, Range::closed(1.0, 10.0)).optional(),
             settings::real("stuck_travel_deg", s.stuck_travel_deg, Range::closed(0.1, 10.0), "deg")
                 .optional(),
             settings::real("max_saturation_s", s.max_saturation_s, Range::closed(0.05, 30.0), "s")
                 .optional(),
             settings::real("unresponsive_effort", s.unresponsive_effort, Range::closed(0.05, 1.0))
                 .optional(),
             settings::real("unresponsive_error_deg", s.unresponsive_error_deg,
                            Range::closed(0.01, 10.0), "deg")
                 .optional(),
             settings::real("unresponsive_s", s.unresponsive_s, Range::closed(0.1, 30.0), "s")
                 .optional(),
             settings::real("contact_lost_N", s.contact_lost_N, Range::closed(0.0, 50.0), "N")
                 .optional(),
             settings::real("contact_lost_s", s.contact_lost_s, Range::closed(0.0, 5.0), "s")
                 .optional(),
             settings::real("attach_min_N", s.attach_min_N, Range::closed(0.0, 100.0), "N")
                 .optional(),
             settings::real("attach_max_N", s.attach_max_N, Range::closed(0.0, 200.0), "N")
                 .optional(),
             settings::real("protective_stop_s", s.protective_stop_s, Range::closed(0.05, 5.0), "s")
                 .optional(),
             settings::real("protective_hold_s", s.protective_hold_s, Range::closed(0.0, 10.0), "s")
                 .optional(),
             settings::real("restart_ramp_s", s.restart_ramp_s, Range::closed(0.1, 30.0), "s")
                 .optional(),
             settings::real("start_ramp_tolerance_deg", s.start_ramp_tolerance_deg,
                            Range::closed(0.05, 5.0), "deg")
                 .optional(),
             settings::real("start_ramp_max_deg", s.start_ramp_max_deg, Range::closed(0.5, 90.0),
                            "deg")
                 .optional(),
             settings::real("start_ramp_max_off_map_deg", s.start_ramp_max_off_map_deg,
                            Range::closed(0.1, 45.0), "deg")
                 .optional(),
             settings::real("start_ramp_speed_share", s.start_ramp_speed_share,
                            Range::closed(0.05, 1.0))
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
    // An ordering between two thresholds: the message sits on the key the file sets (else on
    // the file, naming both).
    const auto ordered = [&](std::string_view low, double low_value, std::string_view high,
                             double high_value, std::string_view why) {
      if (!file.ok() || low_value < high_value) return;
      const std::string text = fmt::format("`{}` in [safety] = {} must be below `{}` = {}: {}", low,
                                           low_value, high, high_value, why);
      const toml::node* at = file.root().at_path(fmt::format("safety.{}", low)).node();
      if (at == nullptr) at = file.root().at_path(fmt::format("safety.{}", high)).node();
      if (at != nullptr)
        file.error(*at, text);
      else
        file.error_about_file(text);
    };
    ordered("attach_min_N", s.attach_min_N, "attach_max_N", s.attach_max_N,
            "the attach window needs a width");
    ordered("start_ramp_tolerance_deg", s.start_ramp_tolerance_deg, "start_ramp_max_deg",
            s.start_ramp_max_deg, "a start within the tolerance needs no ramp");
    ordered("contact_lost_N", s.contact_lost_N, "attach_min_N", s.attach_min_N,
            "a pad that passes the attach check must not count as lost");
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
