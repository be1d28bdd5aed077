#include "engine/plant/body.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <system_error>
#include <utility>

#include <fmt/format.h>

#include "engine/plant/toml_reader.hpp"

namespace dorsa::engine {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

/// A foam dummy: an elliptic cylinder of foam bending at the two spinal levels. Mass from the
/// foam's density and volume; each level's stiffness is that of the foam segment above it as a
/// cantilever under a pure moment, k = E·I/L (bending) and G·J/L (torsion); the pads press the
/// foam as rigid discs on an elastic half-space (Sneddon: k_n = 2·E·a/(1 − ν²); Mindlin:
/// k_t = 8·G·a/(2 − ν)). docs/plant.md, "Foam dummies".
void read_foam(TomlReader& reader, const toml::table& root, Body& body) {
  FoamMaterial foam;
  double depth_m = 0.2, width_m = 0.3, thoracic_length_m = 0.25, contact_radius_m = 0.04;
  double reference_Hz = 1.0, strap_damping = 0.0;
  if (const toml::table* t = reader.table(root, "foam", "")) {
    const std::string_view w = "[foam]";
    reader.allow_only(*t, {"density_kg_m3", "youngs_modulus_Pa", "poisson_ratio", "loss_factor"},
                      w);
    foam.density_kg_m3 = reader.number(*t, "density_kg_m3", 1.0, 2000.0, w).value_or(0);
    foam.youngs_modulus_Pa = reader.number(*t, "youngs_modulus_Pa", 100.0, 1e9, w).value_or(0);
    foam.poisson_ratio = reader.number(*t, "poisson_ratio", 0.0, 0.49, w).value_or(0.3);
    foam.loss_factor = reader.number(*t, "loss_factor", 0.0, 2.0, w).value_or(0);
  }
  if (const toml::table* t = reader.table(root, "shape", "")) {
    const std::string_view w = "[shape]";
    reader.allow_only(*t, {"depth_m", "width_m", "lumbar_length_m", "thoracic_length_m"}, w);
    depth_m = reader.number(*t, "depth_m", 0.02, 1.0, w).value_or(depth_m);
    width_m = reader.number(*t, "width_m", 0.02, 1.0, w).value_or(width_m);
    body.lumbar_length_m = reader.number(*t, "lumbar_length_m", 0.05, 0.5, w).value_or(0.2);
    thoracic_length_m = reader.number(*t, "thoracic_length_m", 0.05, 0.8, w).value_or(0.25);
  }
  if (const toml::table* t = reader.table(root, "pads", "")) {
    const std::string_view w = "[pads]";
    reader.allow_only(*t, {"contact_radius_m", "damping_N_s_per_m"}, w);
    contact_radius_m = reader.number(*t, "contact_radius_m", 0.005, 0.2, w).value_or(0.04);
    strap_damping = reader.number(*t, "damping_N_s_per_m", 0.0, 1e4, w).value_or(0);
  }
  if (const toml::table* t = reader.table(root, "damping", "")) {
    const std::string_view w = "[damping]";
    reader.allow_only(*t, {"reference_frequency_Hz"}, w);
    reference_Hz = reader.number(*t, "reference_frequency_Hz", 0.01, 100.0, w).value_or(1.0);
  }
  if (!reader.ok()) return;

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
  body.lumbar = segment(body.lumbar_length_m);
  body.thoracic = segment(thoracic_length_m);

  const double e = foam.youngs_modulus_Pa;
  const double g = e / (2.0 * (1.0 + foam.poisson_ratio));
  const double i_flexion = std::numbers::pi * a * b * b * b / 4.0;  // bending about y
  const double i_side = std::numbers::pi * b * a * a * a / 4.0;     // bending about x
  const double j_torsion = std::numbers::pi * a * a * a * b * b * b / (a * a + b * b);
  const double omega = 2.0 * std::numbers::pi * reference_Hz;
  const std::array<double, 2> lengths{body.lumbar_length_m, thoracic_length_m};
  for (std::size_t level = 0; level < 2; ++level) {
    const double l = lengths[level];
    const std::array<double, 3> k{e * i_flexion / l, e * i_side / l, g * j_torsion / l};
    for (std::size_t axis = 0; axis < 3; ++axis) {
      body.stiffness_N_m_per_rad[3 * level + axis] = k[axis];
      // Hysteretic loss η as the viscous damping that dissipates as much at the reference
      // frequency: c = η·k/ω.
      body.damping_N_m_s_per_rad[3 * level + axis] = foam.loss_factor * k[axis] / omega;
    }
  }
  PadStrap strap;
  strap.normal_N_per_m =
      2.0 * e * contact_radius_m / (1.0 - foam.poisson_ratio * foam.poisson_ratio);
  strap.tangential_N_per_m = 8.0 * g * contact_radius_m / (2.0 - foam.poisson_ratio);
  strap.normal_N_s_per_m = strap_damping;
  strap.tangential_N_s_per_m = strap_damping;
  body.straps.fill(strap);
  body.gravity_compensation = 0.0;
  body.foam = foam;
}

void read_segment(TomlReader& reader, const toml::table& parent, std::string_view key,
                  SegmentInertia& segment) {
  const std::string where = fmt::format("[segments.{}]", key);
  const toml::table* t = reader.table(parent, key, "[segments]");
  if (t == nullptr) return;
  reader.allow_only(*t, {"mass_kg", "com_m", "inertia_kg_m2"}, where);
  segment.mass_kg = reader.number(*t, "mass_kg", 0.01, 200.0, where).value_or(1.0);
  if (auto com = reader.vector3(*t, "com_m", -1.0, 1.0, where))
    segment.com_m = {(*com)[0], (*com)[1], (*com)[2]};
  if (auto inertia = reader.vector3(*t, "inertia_kg_m2", 1e-6, 100.0, where))
    segment.inertia_kg_m2 = {(*inertia)[0], (*inertia)[1], (*inertia)[2]};
}

void read_per_hinge(TomlReader& reader, const toml::table& parent, std::string_view key,
                    double scale, double max, std::array<double, kTrunkHingeCount>& into) {
  const toml::table* t = reader.table(parent, key, "[resistance]");
  if (t == nullptr) return;
  const std::string where = fmt::format("'{}'", key);
  reader.allow_only(*t,
                    {kTrunkHingeNames[0], kTrunkHingeNames[1], kTrunkHingeNames[2],
                     kTrunkHingeNames[3], kTrunkHingeNames[4], kTrunkHingeNames[5]},
                    where);
  for (std::size_t h = 0; h < kTrunkHingeCount; ++h)
    into[h] = scale * reader.number(*t, kTrunkHingeNames[h], 0.0, max, where).value_or(0.0);
}

void read_volunteer(TomlReader& reader, const toml::table& root, Body& body) {
  if (const toml::table* t = reader.table(root, "segments", "")) {
    reader.allow_only(*t, {"lumbar_length_m", "lumbar", "thoracic"}, "[segments]");
    body.lumbar_length_m =
        reader.number(*t, "lumbar_length_m", 0.05, 0.5, "[segments]").value_or(0.2);
    read_segment(reader, *t, "lumbar", body.lumbar);
    read_segment(reader, *t, "thoracic", body.thoracic);
  }
  if (const toml::table* t = reader.table(root, "resistance", "")) {
    reader.allow_only(*t,
                      {"stiffness_N_m_per_deg", "damping_N_m_s_per_deg", "gravity_compensation"},
                      "[resistance]");
    // Per degree in the file, per radian inside.
    read_per_hinge(reader, *t, "stiffness_N_m_per_deg", kDegPerRad, 100.0,
                   body.stiffness_N_m_per_rad);
    read_per_hinge(reader, *t, "damping_N_m_s_per_deg", kDegPerRad, 10.0,
                   body.damping_N_m_s_per_rad);
    body.gravity_compensation =
        reader.number(*t, "gravity_compensation", 0.0, 1.0, "[resistance]").value_or(1.0);
  }
  if (const toml::table* t = reader.table(root, "pads", "")) {
    reader.allow_only(*t, {"shoulders", "abdomen", "hips"}, "[pads]");
    for (std::string_view region : {"shoulders", "abdomen", "hips"}) {
      const std::string where = fmt::format("[pads.{}]", region);
      const toml::table* r = reader.table(*t, region, "[pads]");
      if (r == nullptr) continue;
      reader.allow_only(
          *r, {"normal_N_per_m", "tangential_N_per_m", "normal_N_s_per_m", "tangential_N_s_per_m"},
          where);
      PadStrap strap;
      strap.normal_N_per_m = reader.number(*r, "normal_N_per_m", 1.0, 1e6, where).value_or(0);
      strap.tangential_N_per_m =
          reader.number(*r, "tangential_N_per_m", 1.0, 1e6, where).value_or(0);
      strap.normal_N_s_per_m = reader.number(*r, "normal_N_s_per_m", 0.0, 1e4, where).value_or(0);
      strap.tangential_N_s_per_m =
          reader.number(*r, "tangential_N_s_per_m", 0.0, 1e4, where).value_or(0);
      for (std::size_t p = 0; p < kPadCount; ++p)
        if (region_name(pad_region(p)) == (region == "hips" ? "pelvis" : region))
          body.straps[p] = strap;
    }
  }
  if (root.get("guarding") != nullptr) {
    const toml::table* t = reader.table(root, "guarding", "");
    if (t == nullptr) return;
    const std::string_view w = "[guarding]";
    reader.allow_only(
        *t, {"mean_interval_s", "min_duration_s", "max_duration_s", "factor", "ramp_s"}, w);
    GuardingSettings g;
    g.mean_interval_s = reader.number(*t, "mean_interval_s", 1.0, 1e5, w).value_or(60);
    g.min_duration_s = reader.number(*t, "min_duration_s", 0.05, 600.0, w).value_or(1);
    g.max_duration_s = reader.number(*t, "max_duration_s", 0.05, 600.0, w).value_or(4);
    g.factor = reader.number(*t, "factor", 1.0, 20.0, w).value_or(3);
    g.ramp_s = reader.number(*t, "ramp_s", 0.0, 10.0, w).value_or(0.2);
    if (g.max_duration_s < g.min_duration_s)
      reader.error_at(t->source(), "[guarding]: max_duration_s is below min_duration_s");
    body.guarding = g;
  }
}

}  // namespace

Result<Body> load_body(const std::filesystem::path& file) {
  TomlReader reader{file};
  if (!reader.ok()) return Result<Body>::failure(reader.take_diagnostics());
  const toml::table& root = reader.root();
  Body body;
  body.name = file.stem().string();
  body.path = file.string();
  body.description = reader.string(root, "description", "").value_or("");
  const std::string kind = reader.string(root, "kind", "").value_or("");
  if (kind == "none") {
    body.kind = BodyKind::none;
    reader.allow_only(root, {"kind", "description"}, "");
  } else if (kind == "foam") {
    body.kind = BodyKind::foam;
    reader.allow_only(root, {"kind", "description", "foam", "shape", "pads", "damping"}, "");
    read_foam(reader, root, body);
  } else if (kind == "volunteer") {
    body.kind = BodyKind::volunteer;
    reader.allow_only(root,
                      {"kind", "description", "stature_m", "mass_kg", "segments", "resistance",
                       "pads", "guarding"},
                      "");
    reader.number(root, "stature_m", 0.5, 2.5, "");
    reader.number(root, "mass_kg", 10.0, 300.0, "");
    read_volunteer(reader, root, body);
  } else if (root.get("kind") != nullptr && root.get("kind")->is_string()) {
    reader.error_at(root.get("kind")->source(),
                    fmt::format("unknown kind '{}': a body is \"none\", \"foam\" or "
                                "\"volunteer\"",
                                kind));
  }
  if (!reader.ok()) return Result<Body>::failure(reader.take_diagnostics());
  return Result<Body>::success(std::move(body));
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
