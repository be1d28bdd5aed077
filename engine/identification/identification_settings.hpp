// The identification's parameters (models/identification.toml, docs/force.md "Identification
// (eq. 5)"): the forgetting rate λ of eq. 5, the regression filter and the excitation it needs.
#pragma once

#include <filesystem>
#include <string_view>

#include "dsl/plan/diagnostic.hpp"

namespace dorsa::engine {

struct IdentificationSettings {
  /// λ of eq. 5 (1/s): a sample τ seconds old weighs e^{−λτ}. 1/λ = 60 s spans a few movements
  /// of a therapy, so one guarding episode (1–4 s) moves the figure little, and still follows a
  /// patient who relaxes over a session.
  double forgetting_rate_per_s = 1.0 / 60.0;
  /// Cut-off of the regression's state-variable filter: above the therapy's motion (sigmoids of
  /// 2 s or more, under 0.5 Hz), below the straps' and the dummies' ringing (about 10 Hz).
  double filter_cutoff_Hz = 0.5;
  /// An axis whose measured posture never spanned this much reports no stiffness: at 5° the
  /// softest dummy's trunk pushes back with about 0.3 N·m, a few times the pad sensors' noise
  /// projected onto the axis; less, and the figure would be noise.
  double min_excursion_deg = 5.0;
  /// An excited axis whose fitted stiffness times its excursion stays under this reports no
  /// stiffness either ("not observed"): the pad sensors' noise on an axis is about 0.1 N·m after
  /// the filter (0.3 N RMS and 0.39 N steps at 0.2–0.45 m), and where the cells cannot see the
  /// force (shear on normal-only cells) the fit shows next to nothing, or less than nothing.
  double min_resistance_N_m = 0.5;
  /// Prior standard deviation of every parameter before data (θ₀ = 0); wide against any trunk
  /// (stiffness under 10 N·m/deg), so the prior does not bias the fit; it also bounds the
  /// covariance against wind-up (forgetting_least_squares.hpp).
  double prior_sigma = 100.0;
};

inline constexpr std::string_view kIdentificationSettingsFile = "identification.toml";

/// Parses an [identification] table; every key optional, unknown keys, wrong types and values
/// out of range are diagnostics.
Result<IdentificationSettings> parse_identification_settings(std::string_view toml_text,
                                                             std::string_view path);

/// Reads and parses a settings file; one that cannot be read is a diagnostic at line 0.
Result<IdentificationSettings> load_identification_settings(const std::filesystem::path& file);

}  // namespace dorsa::engine
