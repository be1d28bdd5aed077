// The body the orthosis holds in simulation, from models/bodies/<name>.toml: nothing ("none"),
// one of the polyurethane foam dummies of §3.2, or a volunteer who holds their own trunk. Every
// value is explained in its file and in docs/plant.md.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "dsl/plan/diagnostic.hpp"
#include "dsl/plan/pads.hpp"
#include "engine/plant/orthosis_layout.hpp"

namespace dorsa::engine {

enum class BodyKind : std::uint8_t {
  none,       ///< no body: the orthosis moves freely
  foam,       ///< a passive polyurethane dummy: light, elastic, carries nothing
  volunteer,  ///< a person: carries their own weight, resists with K_st, guards now and then
};

/// One rigid trunk segment's mass properties in its body frame (origin at its lower joint).
struct SegmentInertia {
  double mass_kg = 1.0;
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d inertia_kg_m2 = Eigen::Vector3d::Ones();  ///< principal, about the COM
};

/// A pad's strap to the body: a spring–damper between the pad (arm tip) and its body point,
/// stiffer along the body's normal (foam and tissue in compression, the strap in tension) than
/// across it (skin and strap in shear).
struct PadStrap {
  double normal_N_per_m = 0.0;
  double tangential_N_per_m = 0.0;
  double normal_N_s_per_m = 0.0;
  double tangential_N_s_per_m = 0.0;
};

/// Episodes of higher resistance (a patient guarding): start times a Poisson process, durations
/// uniform, stiffness and damping multiplied by `factor`, raised and released over `ramp_s`.
struct GuardingSettings {
  double mean_interval_s = 60.0;
  double min_duration_s = 1.0;
  double max_duration_s = 4.0;
  double factor = 3.0;
  double ramp_s = 0.2;
};

/// A foam dummy's material (kept for the documentation and the tests).
struct FoamMaterial {
  double density_kg_m3 = 0.0;
  double youngs_modulus_Pa = 0.0;
  double poisson_ratio = 0.3;
  double loss_factor = 0.0;
};

struct Body {
  std::string name;  ///< the file's stem, e.g. "medium"
  std::string description;
  std::string path;
  BodyKind kind = BodyKind::none;
  double lumbar_length_m = 0.20;  ///< L5–S1 to T12–L1: where trunk_thoracic sits on trunk_lumbar
  SegmentInertia lumbar;
  SegmentInertia thoracic;
  /// K_st and its damping per trunk hinge (kTrunkHingeNames order), SI (per radian).
  std::array<double, kTrunkHingeCount> stiffness_N_m_per_rad{};
  std::array<double, kTrunkHingeCount> damping_N_m_s_per_rad{};
  /// 1: the body's own muscles carry its weight at every posture (volunteers); 0: nothing does.
  double gravity_compensation = 0.0;
  std::array<PadStrap, kPadCount> straps{};
  std::optional<GuardingSettings> guarding;
  std::optional<FoamMaterial> foam;
};

inline constexpr std::string_view kBodiesFolder = "bodies";

/// Reads one body file.
[[nodiscard]] Result<Body> load_body(const std::filesystem::path& file);

/// The bodies in models_dir/bodies, sorted.
[[nodiscard]] std::vector<std::string> body_names(const std::filesystem::path& models_dir);

/// models_dir/bodies/<name>.toml; an unknown name is an error that lists the valid ones.
[[nodiscard]] Result<Body> load_named_body(const std::filesystem::path& models_dir,
                                           std::string_view name);

}  // namespace dorsa::engine
