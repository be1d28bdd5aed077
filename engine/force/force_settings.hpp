// The hybrid force part's parameters (eq. 4's M_m, C_m, K_m, the yield and abandon thresholds),
// read from models/force.toml through the one settings reader. Each value is justified there
// and in docs/force.md.
#pragma once

#include <filesystem>
#include <string_view>

#include "dsl/plan/diagnostic.hpp"

namespace dorsa::engine {

struct ForceSettings {
  /// The reference yields (eq. 4); false: only the supervisor's force hold protects the patient.
  bool yield = true;
  /// A pad's tared force beyond this share of its limit F⁺ drives the impedance (eq. 4's f_ext
  /// is the excess over it), and plan time starts to slow.
  double yield_fraction = 0.8;
  /// At this share plan time stands still (linear from 1 at yield_fraction): the movement goes no
  /// further while only the yield gives way.
  double stall_fraction = 0.95;
  /// Eq. 4 per trunk axis, in the posture's degrees: M_m, C_m, K_m.
  double inertia_N_m_s2_per_deg = 0.01;
  double damping_N_m_s_per_deg = 0.2;
  double stiffness_N_m_per_deg = 0.1;
  /// The yield gives way at most this far on any axis; beyond, yielding cannot help (the
  /// supervisor's hold and stop remain).
  double max_yield_deg = 30.0;
  /// Held at or above stall_fraction this long within one yield episode: the movement is
  /// abandoned and the orthosis returns to neutral.
  double abandon_after_s = 5.0;
  /// The return to neutral peaks at this share of the segment's speed limit …
  double return_speed_fraction = 0.5;
  /// … and takes at least this long (minimum jerk, the CPM convention of a gentle reversal).
  double min_return_s = 2.0;
};

/// Parses a [force] table; every key optional (defaults above), unknown keys, wrong types and
/// values out of range are diagnostics.
Result<ForceSettings> parse_force_settings(std::string_view toml_text, std::string_view path);

inline constexpr std::string_view kForceSettingsFile = "force.toml";

/// Reads and parses a settings file; one that cannot be read is a diagnostic at line 0.
Result<ForceSettings> load_force_settings(const std::filesystem::path& file);

}  // namespace dorsa::engine
