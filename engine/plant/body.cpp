#include "engine/plant/body.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <span>
#include <system_error>
#include <utility>

#include <fmt/format.h>

#include "dsl/settings/settings_file.hpp"

namespace dorsa::engine {

namespace {

using settings::Range;

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

/// A foam dummy: an elliptic cylinder of foam bending at the two spinal levels. Mass from the
/// foam's density and volume; each level's stiffness is that of the foam segment above it as a
/// cantilever under a pure moment, k = E·I/L (bending) and G·J/L (torsion); the pads press the
/// foam as rigid discs on an elastic half-space (Sneddon: k_n = 2·E·a/(1 − ν²); Mindlin:
/// k_t = 8·G·a/(2 − ν)). docs/plant.md, "Foam dummies".
void read_foam(settings::SettingsFile& f, Body& profile, const settings::Fields& common) {
  FoamMaterial foam;
  double depth_m = 0.2, width_m = 0.3, thoracic_length_m = 0.25, contact_radius_m = 0.04;
  double reference_Hz = 1.0, strap_damping = 0.0;
  settings::Fields fields = common;
  fields.push_back(settings::table(
      "foam",
      {settings::real("density_kg_m3", foam.density_kg_m3, Range::closed(1.0, 2000.0), "kg/m3"),
       settings::real("youngs_modulus_Pa", foam.youngs_modulus_Pa, Range::closed(100.0, 1e9), "Pa"),
       settings::real("poisson_ratio", foam.poisson_ratio, Range::closed(0.0, 0.49)),
       settings::real("loss_factor", foam.loss_factor, Range::closed(0.0, 2.0))}));
  fields.push_back(settings::table(
      "shape",
      {settings::real("depth_m", depth_m, Range::closed(0.02, 1.0), "m"),
       settings::real("width_m", width_m, Range::closed(0.02, 1.0), "m"),
       settings::real("lumbar_length_m", profile.lumbar_length_m, Range::closed(0.05, 0.5), "m"),
       settings::real("thoracic_length_m", thoracic_length_m, Range::closed(0.05, 0.8), "m")}));
  fields.push_back(settings::table(
      "pads",
      {settings::real("contact_radius_m", contact_radius_m, Range::closed(0.005, 0.2), "m"),
       settings::real("damping_N_s_per_m", strap_damping, Range::closed(0.0, 1e4), "N s/m")}));
  fields.push_back(settings::table(
      "damping",
      {settings::real("reference_frequency_Hz", reference_Hz, Range::closed(0.01, 100.0), "Hz")}));
  f.read(f.root(), "", fields);
  if (!f.ok()) return;

  const double a = 0.5 * width_m;  // semi-axis along y
  const double b = 0.5 * depth_m;  // semi-axis along x
  const double area = std::numbers::pi * a * b;
  const auto segment = [&](double length_m) {
    SegmentInertia s;
    s.mass_kg = foam.density_kg_m3 * area * length_m;
    s.com_m = {0.0, 0.0, 0.5 * length_m};
    const double h2 = length_m * length_m / 12.0;
    s.inertia_kg_m2 = {s.mass_kg * (a * a / 4.0 + h2), s.mass_kg * (b * b / 4.0 + h2),
                       s.mass_kg * (a * a + b * b) / 4.0};
    return s;
  };
  profile.lumbar = segment(profile.lumbar_length_m);
  profile.thoracic = segment(thoracic_length_m);

  const double e = foam.youngs_modulus_Pa;
  const double g = e / (2.0 * (1.0 + foam.poisson_ratio));
  const double i_flexion = std::numbers::pi * a * b * b * b / 4.0;  // bending about y
  const double i_side = std::numbers::pi * b * a * a * a / 4.0;     // bending about x
  const double j_torsion = std::numbers::pi * a * a * a * b * b * b / (a * a + b * b);
  const double omega = 2.0 * std::numbers::pi * reference_Hz;
  const std::array<double, 2> lengths{profile.lumbar_length_m, thoracic_length_m};
  for (std::size_t level = 0; level < 2; ++level) {
    const double l = lengths[level];
    const std::array<double, 3> k{e * i_flexion / l, e * i_side / l, g * j_torsion / l};
    for (std::size_t axis = 0; axis < 3; ++axis) {
      profile.stiffness_N_m_per_rad[3 * level + axis] = k[axis];
      // Hysteretic loss η as the viscous damping that dissipates as much at the reference
      // frequency: c = η·k/ω.
      profile.damping_N_m_s_per_rad[3 * level + axis] = foam.loss_factor * k[axis] / omega;
    }
  }
  PadStrap strap;
  strap.normal_N_per_m =
      2.0 * e * contact_radius_m / (1.0 - foam.poisson_ratio * foam.poisson_ratio);
  strap.tangential_N_per_m = 8.0 * g * contact_radius_m / (2.0 - foam.poisson_ratio);
  strap.normal_N_s_per_m = strap_damping;
  strap.tangential_N_s_per_m = strap_damping;
  profile.straps.fill(strap);
  profile.gravity_compensation = 0.0;
  profile.foam = foam;
}

settings::Field segment(std::string_view key, SegmentInertia& segment) {
  return settings::table(
      key, {settings::real("mass_kg", segment.mass_kg, Range::closed(0.01, 200.0), "kg"),
            settings::reals("com_m", std::span<double>(segment.com_m.data(), 3),
                            Range::closed(-1.0, 1.0), "m"),
            settings::reals("inertia_kg_m2", std::span<double>(segment.inertia_kg_m2.data(), 3),
                            Range::closed(1e-6, 100.0), "kg m2")});
}

settings::Field strap(std::string_view region, PadStrap& strap) {
  return settings::table(
      region,
      {settings::real("normal_N_per_m", strap.normal_N_per_m, Range::closed(1.0, 1e6), "N/m"),
       settings::real("tangential_N_per_m", strap.tangential_N_per_m, Range::closed(1.0, 1e6),
                      "N/m"),
       settings::real("normal_N_s_per_m", strap.normal_N_s_per_m, Range::closed(0.0, 1e4), "N s/m"),
       settings::real("tangential_N_s_per_m", strap.tangential_N_s_per_m, Range::closed(0.0, 1e4),
                      "N s/m")});
}

void read_volunteer(settings::SettingsFile& f, Body& profile,
                    const settings::Fields& common) {
  double stature_m = 0.0, mass_kg = 0.0;  // checked for plausibility; the segments carry the body
  std::array<double, kTrunkHingeCount> stiffness_per_deg{}, damping_per_deg{};
  std::array<PadStrap, 3> straps{};
  constexpr std::array<std::string_view, 3> kRegions{"shoulders", "abdomen", "hips"};
  GuardingSettings g;
  bool guarding = false;
  settings::Fields fields = common;
  fields.push_back(settings::real("stature_m", stature_m, Range::closed(0.5, 2.5), "m"));
  fields.push_back(settings::real("mass_kg", mass_kg, Range::closed(10.0, 300.0), "kg"));
  fields.push_back(settings::table(
      "segments",
      {settings::real("lumbar_length_m", profile.lumbar_length_m, Range::closed(0.05, 0.5), "m"),
       segment("lumbar", profile.lumbar), segment("thoracic", profile.thoracic)}));
  fields.push_back(settings::table(
      "resistance", {settings::per_name("stiffness_N_m_per_deg", kTrunkHingeNames, "hinge", true,
                                        stiffness_per_deg, Range::closed(0.0, 100.0), "N m/deg"),
                     settings::per_name("damping_N_m_s_per_deg", kTrunkHingeNames, "hinge", true,
                                        damping_per_deg, Range::closed(0.0, 10.0), "N m s/deg"),
                     settings::real("gravity_compensation", profile.gravity_compensation,
                                    Range::closed(0.0, 1.0))}));
  fields.push_back(
      settings::table("pads", {strap(kRegions[0], straps[0]), strap(kRegions[1], straps[1]),
                               strap(kRegions[2], straps[2])}));
  fields.push_back(
      settings::table(
          "guarding",
          {settings::real("mean_interval_s", g.mean_interval_s, Range::closed(1.0, 1e5), "s"),
           settings::real("min_duration_s", g.min_duration_s, Range::closed(0.05, 600.0), "s"),
           settings::real("max_duration_s", g.max_duration_s, Range::closed(0.05, 600.0), "s"),
           settings::real("factor", g.factor, Range::closed(1.0, 20.0)),
           settings::real("ramp_s", g.ramp_s, Range::closed(0.0, 10.0), "s")})
          .optional()
          .seen(guarding));
  f.read(f.root(), "", fields);
  // Per degree in the file, per radian inside.
  for (std::size_t h = 0; h < kTrunkHingeCount; ++h) {
    profile.stiffness_N_m_per_rad[h] = kDegPerRad * stiffness_per_deg[h];
    profile.damping_N_m_s_per_rad[h] = kDegPerRad * damping_per_deg[h];
  }
  for (std::size_t r = 0; r < kRegions.size(); ++r)
    for (std::size_t p = 0; p < kPadCount; ++p)
      if (region_name(pad_region(p)) == (kRegions[r] == "hips" ? "pelvis" : kRegions[r]))
        profile.straps[p] = straps[r];
  if (guarding && f.ok()) {
    if (g.max_duration_s < g.min_duration_s)
      f.error(*f.root().at_path("guarding.max_duration_s").node(),
              fmt::format("`max_duration_s` in [guarding] = {} s must not be below "
                          "`min_duration_s` = {} s",
                          g.max_duration_s, g.min_duration_s));
    profile.guarding = g;
  }
}

constexpr std::array<settings::Choice<BodyKind>, 3> kKinds{
    {{"none", BodyKind::none}, {"foam", BodyKind::foam}, {"volunteer", BodyKind::volunteer}}};

}  // namespace

Result<Body> load_body(const std::filesystem::path& file) {
  settings::SettingsFile f = settings::SettingsFile::read(file);
  if (!f.parsed()) return Result<Body>::failure(f.take_diagnostics());
  Body profile;
  profile.name = file.stem().string();
  profile.path = file.string();
  // The kind decides which tables the file has: read it first.
  std::optional<BodyKind> kind;
  if (const std::optional<std::string_view> word = f.root()["kind"].value<std::string_view>())
    for (const settings::Choice<BodyKind>& c : kKinds)
      if (c.word == *word) kind = c.value;
  BodyKind declared = BodyKind::none;
  const settings::Fields common{settings::choice("kind", declared, kKinds),
                                settings::string("description", profile.description)};
  if (!kind) {
    // Only the kind's own error (or its absence): the other keys depend on it.
    settings::Fields fields = common;
    for (auto&& [key, node] : f.root())
      if (key.str() != "kind" && key.str() != "description")
        fields.push_back(settings::custom(key.str(), [](const toml::node&, const toml::key&) {}));
    f.read(f.root(), "", fields);
  } else if (*kind == BodyKind::none) {
    f.read(f.root(), "", common);
  } else if (*kind == BodyKind::foam) {
    read_foam(f, profile, common);
  } else {
    read_volunteer(f, profile, common);
  }
  profile.kind = declared;
  if (!f.ok()) return Result<Body>::failure(f.take_diagnostics());
  return Result<Body>::success(std::move(profile), f.take_diagnostics());
}

std::vector<std::string> body_names(const std::filesystem::path& models_dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(models_dir / kBodiesFolder, ec)) {
    if (entry.path().extension() == ".toml") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

Result<Body> load_named_body(const std::filesystem::path& models_dir, std::string_view name) {
  const std::vector<std::string> names = body_names(models_dir);
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    Diagnostic d;
    d.path = (models_dir / kBodiesFolder).string();
    d.message = names.empty() ? fmt::format("unknown body '{}': no bodies in this folder", name)
                              : fmt::format("unknown body '{}'; the bodies are: {}", name,
                                            fmt::join(names, ", "));
    return Result<Body>::failure({std::move(d)});
  }
  return load_body(models_dir / kBodiesFolder / (std::string{name} + ".toml"));
}

}  // namespace dorsa::engine
