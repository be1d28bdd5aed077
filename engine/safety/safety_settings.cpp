#include "engine/safety/safety_settings.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>

#include <fmt/format.h>
#include <toml++/toml.h>

namespace dorsa::engine {
namespace {

Diagnostic at(const toml::source_region& where, std::string_view path, std::string message) {
  Diagnostic d;
  d.path = std::string(path);
  d.line = static_cast<std::uint32_t>(where.begin.line);
  d.column = static_cast<std::uint32_t>(where.begin.column);
  d.message = std::move(message);
  return d;
}

}  // namespace

Result<SafetySettings> parse_safety_settings(std::string_view toml_text, std::string_view path) {
  toml::table root;
  try {
    root = toml::parse(toml_text, path);
  } catch (const toml::parse_error& error) {
    return Result<SafetySettings>::failure(
        {at(error.source(), path, std::string(error.description()))});
  }
  Diagnostics errors;
  SafetySettings s;
  const toml::table* table = root["safety"].as_table();
  if (table == nullptr) {
    Diagnostic d;
    d.path = std::string(path);
    d.message = "missing [safety] table";
    return Result<SafetySettings>::failure({d});
  }
  struct Field {
    std::string_view key;
    double* value;
    double min, max;
  };
  double stale = s.max_stale_frames;
  const Field fields[] = {
      {"max_tracking_error_deg", &s.max_tracking_error_deg, 0.1, 45.0},
      {"force_hold_fraction", &s.force_hold_fraction, 0.1, 1.0},
      {"force_resume_fraction", &s.force_resume_fraction, 0.05, 1.0},
      {"force_stop_fraction", &s.force_stop_fraction, 1.0, 2.0},
      {"max_force_hold_s", &s.max_force_hold_s, 0.0, 120.0},
      {"joint_limit_margin_deg", &s.joint_limit_margin_deg, 0.0, 10.0},
      {"max_stale_frames", &stale, 1.0, 100.0},
      {"speed_window_s", &s.speed_window_s, 0.01, 0.3},
      {"joint_speed_factor", &s.joint_speed_factor, 1.0, 10.0},
      {"joint_speed_margin_deg_s", &s.joint_speed_margin_deg_s, 0.0, 100.0},
      {"trunk_speed_factor", &s.trunk_speed_factor, 1.0, 10.0},
      {"jump_factor", &s.jump_factor, 1.0, 10.0},
      {"stuck_travel_deg", &s.stuck_travel_deg, 0.1, 10.0},
      {"max_saturation_s", &s.max_saturation_s, 0.05, 30.0},
      {"contact_lost_N", &s.contact_lost_N, 0.0, 50.0},
      {"contact_lost_s", &s.contact_lost_s, 0.0, 5.0},
      {"attach_min_N", &s.attach_min_N, 0.0, 100.0},
      {"attach_max_N", &s.attach_max_N, 0.0, 200.0},
      {"protective_stop_s", &s.protective_stop_s, 0.05, 5.0},
      {"protective_hold_s", &s.protective_hold_s, 0.0, 10.0},
      {"restart_ramp_s", &s.restart_ramp_s, 0.1, 30.0},
  };
  for (const auto& [key, node] : *table) {
    const Field* field = nullptr;
    for (const Field& f : fields)
      if (f.key == key.str()) field = &f;
    if (field == nullptr) {
      errors.push_back(at(key.source(), path, fmt::format("unknown setting '{}'", key.str())));
      continue;
    }
    const std::optional<double> v = node.value<double>();
    if (!v) {
      errors.push_back(at(node.source(), path, fmt::format("'{}' must be a number", key.str())));
    } else if (*v < field->min || *v > field->max) {
      errors.push_back(
          at(node.source(), path,
             fmt::format("'{}' is {}, outside [{}, {}]", key.str(), *v, field->min, field->max)));
    } else {
      *field->value = *v;
    }
  }
  if (s.force_resume_fraction >= s.force_hold_fraction)
    errors.push_back(at(table->source(), path,
                        "force_resume_fraction must be below force_hold_fraction (hysteresis)"));
  if (s.attach_min_N >= s.attach_max_N)
    errors.push_back(at(table->source(), path, "attach_min_N must be below attach_max_N"));
  if (s.contact_lost_N >= s.attach_min_N)
    errors.push_back(at(table->source(), path,
                        "contact_lost_N must be below attach_min_N (a pad that passes the attach "
                        "check must not count as lost)"));
  s.max_stale_frames = static_cast<std::uint32_t>(stale);
  if (!errors.empty()) {
    // toml::table is ordered by key, not by position: report in file order.
    std::stable_sort(errors.begin(), errors.end(), [](const Diagnostic& a, const Diagnostic& b) {
      return std::tie(a.line, a.column) < std::tie(b.line, b.column);
    });
    return Result<SafetySettings>::failure(std::move(errors));
  }
  return Result<SafetySettings>::success(s);
}

Result<SafetySettings> load_safety_settings(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  if (in) text << in.rdbuf();
  if (!in) {
    Diagnostic d;
    d.path = file.string();
    d.message = "cannot read the safety settings";
    return Result<SafetySettings>::failure({d});
  }
  return parse_safety_settings(text.str(), file.string());
}

}  // namespace dorsa::engine
