#include "engine/trajectory/linear_kinematic_map.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dsl/settings/settings_file.hpp"
#include "dsl/text/closest_word.hpp"

namespace dorsa::engine {

LinearKinematicMap::LinearKinematicMap(const KinematicCoefficients& deg_per_deg,
                                       const JointLimits& limits)
    : deg_per_deg_(deg_per_deg), limits_(limits) {}

JointVector LinearKinematicMap::joints_deg(const TrunkPosture& posture) const {
  const Eigen::Vector3d axes{posture.flexion_deg, posture.side_flexion_deg, posture.rotation_deg};
  return deg_per_deg_ * axes;
}

JointLimits LinearKinematicMap::range_over(const PostureMaxima& maxima) const {
  JointLimits range{};
  for (std::size_t j = 0; j < kJointCount; ++j) {
    for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
      // Linear in each axis: the extremes sit at the axis's own extremes, independently.
      const double c = deg_per_deg_(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(a));
      const double at_positive = c * maxima[a].positive_deg;
      const double at_negative = -c * maxima[a].negative_deg;
      range[j].min_deg += std::min(at_positive, at_negative);
      range[j].max_deg += std::max(at_positive, at_negative);
    }
  }
  return range;
}

namespace {

constexpr std::string_view kJointArrayKey = "joint";

/// The trunk axes' names as the keys of deg_per_deg (the CSV columns of the axes, posture.hpp).
constexpr std::array<std::string_view, kTrunkAxisCount> axis_names() {
  std::array<std::string_view, kTrunkAxisCount> names{};
  for (std::size_t a = 0; a < kTrunkAxisCount; ++a)
    names[a] = axis_name(kTrunkAxes[a]);
  return names;
}

class Loader {
 public:
  explicit Loader(settings::SettingsFile& file) : f_(file) {}

  Result<LinearKinematicMap> run() {
    if (!f_.parsed()) return Result<LinearKinematicMap>::failure(f_.take_diagnostics());
    std::string description;
    bool joints_seen = false;
    f_.read(f_.root(), "",
            {settings::string("description", description).optional(),
             settings::custom(kJointArrayKey,
                              [this](const toml::node& node, const toml::key&) {
                                if (!node.is_array_of_tables())
                                  return f_.error(node,
                                                  fmt::format("`joint` must be tables written "
                                                              "[[joint]], not {}",
                                                              settings::type_name(node)));
                                for (const toml::node& entry : *node.as_array())
                                  read_joint(*entry.as_table());
                              })
                 .because("one [[joint]] table per joint")
                 .seen(joints_seen)});

    std::vector<std::string_view> missing;
    for (std::size_t j = 0; j < kJointCount; ++j)
      if (!defined_at_[j]) missing.push_back(kJointNames[j]);
    for (const auto& [name, where] : unknown_) {
      // Prefer a joint the file lacks: "alpha6" is more likely alpha5 when alpha5 is missing.
      const std::span<const std::string_view> candidates =
          closest_name(name, missing) ? std::span<const std::string_view>(missing)
                                      : std::span<const std::string_view>(kJointNames);
      f_.error_with_note(where,
                         fmt::format("unknown joint `{}`{}", name, did_you_mean(name, candidates)),
                         toml::source_region{},
                         "joints are theta11 ... theta63 (arm i, joint j) and alpha1 ... alpha5 "
                         "(the column)");
    }
    if (!missing.empty() && joints_seen && f_.root()[kJointArrayKey].is_array_of_tables())
      f_.error_about_file(
          fmt::format("missing joint{} {}: every joint needs exactly one "
                      "[[joint]] table",
                      missing.size() == 1 ? "" : "s", settings::listing(missing)));
    if (!f_.ok()) return Result<LinearKinematicMap>::failure(f_.take_diagnostics());
    LinearKinematicMap map{coefficients_, limits_};
    check_clinical_range(map);
    if (!f_.ok()) return Result<LinearKinematicMap>::failure(f_.take_diagnostics());
    return Result<LinearKinematicMap>::success(std::move(map), f_.take_diagnostics());
  }

 private:
  void read_joint(const toml::table& entry) {
    const toml::node* name_node = entry.get("name");
    std::optional<std::size_t> index;
    std::string where = "[[joint]]";
    if (const std::optional<std::string_view> name =
            name_node ? name_node->value<std::string_view>() : std::nullopt) {
      index = joint_index(*name);
      if (!index) {
        // Reported once every entry is read, so that the suggestion can prefer a missing joint.
        unknown_.push_back({std::string(*name), name_node->source()});
        return;
      }
      where = fmt::format("[[joint]] `{}`", *name);
      if (defined_at_[*index]) {
        f_.error_with_note(name_node->source(), fmt::format("joint `{}` is defined twice", *name),
                           *defined_at_[*index], "first defined here");
        return;
      }
      defined_at_[*index] = name_node->source();
    }
    std::string name;
    std::array<double, kTrunkAxisCount> gains{};
    double min_deg = 0.0, max_deg = 0.0;
    constexpr std::array<std::string_view, kTrunkAxisCount> kAxes = axis_names();
    const std::size_t errors_before = f_.error_count();
    f_.read(entry, where,
            {settings::string("name", name),
             settings::per_name("deg_per_deg", kAxes, "trunk axis", true, gains,
                                settings::Range::any(), "deg/deg")
                 .because("degrees of joint per degree of each trunk axis"),
             settings::real("min_deg", min_deg, settings::Range::any(), "deg"),
             settings::real("max_deg", max_deg, settings::Range::any(), "deg")});
    if (!index || f_.error_count() != errors_before) return;
    const auto row = static_cast<Eigen::Index>(*index);
    for (std::size_t a = 0; a < kTrunkAxisCount; ++a)
      coefficients_(row, static_cast<Eigen::Index>(a)) = gains[a];
    limits_[*index] = {min_deg, max_deg};
    if (min_deg >= max_deg) {
      f_.error(*entry.get("min_deg"),
               fmt::format("`min_deg`{} = {:g} deg must be below `max_deg` = {:g} deg",
                           settings::SettingsFile::in(where), min_deg, max_deg));
    } else if (min_deg > 0.0 || max_deg < 0.0) {
      f_.error(*entry.get(min_deg > 0.0 ? "min_deg" : "max_deg"),
               fmt::format("the limits [{:g}, {:g}] deg{} exclude 0, the joint's angle in the "
                           "neutral posture",
                           min_deg, max_deg, settings::SettingsFile::in(where)));
    }
  }

  /// Every posture the clinical maxima allow (paper §2.4) must be within the joints' limits,
  /// else a valid therapy would be refused for a model error.
  void check_clinical_range(const LinearKinematicMap& map) {
    const JointLimits needed = map.range_over(kClinicalMaxima);
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const JointLimit& limit = limits_[j];
      if (limit.contains(needed[j].min_deg) && limit.contains(needed[j].max_deg)) continue;
      f_.error(*defined_at_[j],
               fmt::format("joint `{}`: the clinical maxima need [{:.1f}, {:.1f}] deg but its "
                           "limits are [{:g}, {:g}] deg",
                           kJointNames[j], needed[j].min_deg, needed[j].max_deg, limit.min_deg,
                           limit.max_deg));
    }
  }

  settings::SettingsFile& f_;
  KinematicCoefficients coefficients_ = KinematicCoefficients::Zero();
  JointLimits limits_{};
  std::array<std::optional<toml::source_region>, kJointCount> defined_at_{};
  std::vector<std::pair<std::string, toml::source_region>> unknown_;
};

}  // namespace

Result<LinearKinematicMap> parse_linear_kinematic_map(std::string_view toml,
                                                      const std::string& path) {
  settings::SettingsFile file = settings::SettingsFile::parse(toml, path);
  return Loader{file}.run();
}

Result<LinearKinematicMap> load_linear_kinematic_map(const std::filesystem::path& path) {
  settings::SettingsFile file = settings::SettingsFile::read(path);
  return Loader{file}.run();
}

}  // namespace dorsa::engine
