#include "engine/plant/joint_motors.hpp"

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dsl/settings/settings_file.hpp"

namespace dorsa::engine {
namespace {

using settings::Range;

/// One [[group]]: its motor, for every joint it names.
void read_group(settings::SettingsFile& f, const toml::table& group, std::size_t ordinal,
                JointMotors& motors,
                std::array<std::optional<std::string>, kJointCount>& group_of) {
  std::string name;
  if (const std::optional<std::string_view> n = group["name"].value<std::string_view>()) name = *n;
  const std::string where =
      name.empty() ? fmt::format("[[group]] {}", ordinal) : fmt::format("[[group]] `{}`", name);
  DcMotor motor;
  std::string description;
  std::vector<std::string> joints;
  f.read(group, where,
         {settings::string("name", name), settings::string("motor", description).optional(),
          settings::strings("joints", joints),
          settings::real("supply_V", motor.supply_V, Range::closed(1.0, 1000.0), "V"),
          settings::real("gear_ratio", motor.gear_ratio, Range::closed(1.0, 1e5)),
          settings::real("gear_efficiency", motor.gear_efficiency, Range::closed(0.05, 1.0)),
          settings::real("torque_constant_N_m_per_A", motor.torque_constant_N_m_per_A,
                         Range::closed(1e-5, 10.0), "N m/A"),
          settings::real("back_emf_V_s_per_rad", motor.back_emf_V_s_per_rad,
                         Range::closed(1e-5, 10.0), "V s/rad"),
          settings::real("resistance_ohm", motor.resistance_ohm, Range::closed(1e-3, 1e4), "ohm"),
          settings::real("rotor_inertia_kg_m2", motor.rotor_inertia_kg_m2, Range::closed(0.0, 1.0),
                         "kg m2")});
  const toml::array* listed = group.get_as<toml::array>("joints");
  if (listed == nullptr) return;
  for (std::size_t k = 0; k < joints.size() && k < listed->size(); ++k) {
    const std::string& joint = joints[k];
    const toml::node& at = *listed->get(k);
    const std::optional<std::size_t> index = joint_index(joint);
    if (!index)
      f.unknown(at.source(), "joint", joint, where, kJointNames);
    else if (group_of[*index])
      f.error(at, fmt::format("joint `{}`{} is already in [[group]] `{}`: a joint has one motor",
                              joint, settings::SettingsFile::in(where), *group_of[*index]));
    else
      group_of[*index] = name, motors[*index] = motor;
  }
}

}  // namespace

Result<JointMotors> load_joint_motors(const std::filesystem::path& file) {
  settings::SettingsFile f = settings::SettingsFile::read(file);
  JointMotors motors{};
  std::array<std::optional<std::string>, kJointCount> group_of{};
  std::string description;
  if (f.parsed())
    f.read(f.root(), "",
           {settings::string("description", description).optional(),
            settings::custom("group", [&](const toml::node& node, const toml::key&) {
              if (!node.is_array_of_tables())
                return f.error(node, fmt::format("`group` must be tables written [[group]], not {}",
                                                 settings::type_name(node)));
              std::size_t ordinal = 0;
              for (const toml::node& g : *node.as_array())
                read_group(f, *g.as_table(), ++ordinal, motors, group_of);
            }).because("[[group]] tables, each with its joints and their motor")});
  std::vector<std::string_view> missing;
  for (std::size_t j = 0; j < kJointCount; ++j)
    if (!group_of[j]) missing.push_back(kJointNames[j]);
  if (!missing.empty() && f.ok())
    f.error_about_file(
        fmt::format("no motor for {}: every joint needs a [[group]]", settings::listing(missing)));
  if (!f.ok()) return Result<JointMotors>::failure(f.take_diagnostics());
  return Result<JointMotors>::success(motors, f.take_diagnostics());
}

}  // namespace dorsa::engine
