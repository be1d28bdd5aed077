#include "engine/trajectory/linear_kinematic_map.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <optional>
#include <span>
#include <sstream>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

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

// The loader's keys. Axis keys are the CSV column names of the axes (posture.hpp).
constexpr std::string_view kJointArrayKey = "joint";
constexpr std::string_view kDescriptionKey = "description";
constexpr std::string_view kNameKey = "name";
constexpr std::string_view kCoefficientsKey = "deg_per_deg";
constexpr std::string_view kMinKey = "min_deg";
constexpr std::string_view kMaxKey = "max_deg";

/// "; did you mean 'x'?" when one candidate is close, else "".
template <class Names>
std::string suggestion(std::string_view word, const Names& candidates) {
  return did_you_mean(word, std::span<const std::string_view>(candidates), '\'');
}

class Loader {
 public:
  explicit Loader(const std::string& path) : path_(path) {}

  Result<LinearKinematicMap> run(std::string_view text) {
    toml::table document;
    try {
      document = toml::parse(text, path_);
    } catch (const toml::parse_error& error) {
      error_at(error.source(), fmt::format("invalid TOML: {}", error.description()));
      return Result<LinearKinematicMap>::failure(std::move(diagnostics_));
    }

    const toml::array* joints = nullptr;
    for (const auto& [key, node] : document) {
      if (key.str() == kJointArrayKey) {
        joints = node.as_array();
        if (joints == nullptr || !joints->is_array_of_tables())
          error_at(node.source(), "'joint' must be an array of tables, written [[joint]]");
      } else if (key.str() == kDescriptionKey) {
        if (!node.is_string()) error_at(node.source(), "'description' must be a string");
      } else {
        error_at(key.source(),
                 fmt::format("unknown key '{}'{}", key.str(),
                             suggestion(key.str(), std::array{kJointArrayKey, kDescriptionKey})));
      }
    }
    if (joints == nullptr) {
      if (!has_errors(diagnostics_))
        error_at_file("no joints: the map needs one [[joint]] table per joint");
      return Result<LinearKinematicMap>::failure(std::move(diagnostics_));
    }
    if (joints->is_array_of_tables())
      for (const toml::node& entry : *joints)
        read_joint(*entry.as_table());

    std::vector<std::string_view> missing;
    for (std::size_t j = 0; j < kJointCount; ++j)
      if (!defined_at_[j]) missing.push_back(kJointNames[j]);
    for (const auto& [name, where] : unknown_) {
      std::string hint = suggestion(name, missing);
      if (hint.empty()) hint = suggestion(name, kJointNames);
      error_at(where, fmt::format("unknown joint '{}'{}", name, hint),
               "joints are theta11 ... theta63 (arm i, joint j) and alpha1 ... alpha5 (the "
               "column)");
    }
    if (!missing.empty() && joints->is_array_of_tables())
      error_at_file(fmt::format("missing joint{} {}: every joint needs exactly one [[joint]] table",
                                missing.size() == 1 ? "" : "s", fmt::join(missing, ", ")));

    // In the order of the file (toml++ iterates keys sorted), whole-file ones last.
    std::stable_sort(diagnostics_.begin(), diagnostics_.end(),
                     [](const Diagnostic& a, const Diagnostic& b) {
                       const auto key = [](const Diagnostic& d) {
                         return std::pair{d.line == 0 ? UINT32_MAX : d.line, d.column};
                       };
                       return key(a) < key(b);
                     });
    if (has_errors(diagnostics_))
      return Result<LinearKinematicMap>::failure(std::move(diagnostics_));
    LinearKinematicMap map{coefficients_, limits_};
    check_clinical_range(map);
    if (has_errors(diagnostics_))
      return Result<LinearKinematicMap>::failure(std::move(diagnostics_));
    return Result<LinearKinematicMap>::success(std::move(map), std::move(diagnostics_));
  }

 private:
  void read_joint(const toml::table& entry) {
    const toml::node* name_node = entry.get(kNameKey);
    if (name_node == nullptr) {
      error_at(entry.source(), "[[joint]] without a 'name'");
      return;
    }
    const std::optional<std::string_view> name = name_node->value<std::string_view>();
    if (!name) {
      error_at(name_node->source(), "'name' must be a string, e.g. name = \"alpha1\"");
      return;
    }
    const std::optional<std::size_t> index = joint_index(*name);
    if (!index) {
      // Reported once every entry is read, so that the suggestion can prefer a missing joint.
      unknown_.push_back({std::string(*name), name_node->source()});
      return;
    }
    if (defined_at_[*index]) {
      Diagnostic duplicate = at(Severity::error, name_node->source(),
                                fmt::format("joint '{}' is defined twice", *name));
      duplicate.notes.push_back(at(Severity::note, *defined_at_[*index], "first defined here"));
      diagnostics_.push_back(std::move(duplicate));
      return;
    }
    defined_at_[*index] = name_node->source();

    for (const auto& [key, node] : entry) {
      const std::string_view k = key.str();
      if (k != kNameKey && k != kCoefficientsKey && k != kMinKey && k != kMaxKey)
        error_at(
            key.source(),
            fmt::format("unknown key '{}' in joint '{}'{}", k, *name,
                        suggestion(k, std::array{kNameKey, kCoefficientsKey, kMinKey, kMaxKey})));
    }

    const auto row = static_cast<Eigen::Index>(*index);
    if (const toml::node* node = entry.get(kCoefficientsKey); node == nullptr) {
      error_at(entry.source(),
               fmt::format("joint '{}' has no '{}' (degrees of joint per degree of each trunk "
                           "axis, e.g. deg_per_deg = {{ flexion = 0.5, side_flexion = 0.0, "
                           "rotation = 0.0 }})",
                           *name, kCoefficientsKey));
    } else if (const toml::table* gains = node->as_table(); gains == nullptr) {
      error_at(node->source(),
               fmt::format("'{}' must be a table of the three trunk axes", kCoefficientsKey));
    } else {
      for (const auto& [key, value] : *gains) {
        const bool is_axis = std::any_of(kTrunkAxes.begin(), kTrunkAxes.end(),
                                         [&](TrunkAxis a) { return axis_name(a) == key.str(); });
        if (!is_axis) {
          std::array<std::string_view, kTrunkAxisCount> axes{};
          for (std::size_t a = 0; a < kTrunkAxisCount; ++a)
            axes[a] = axis_name(kTrunkAxes[a]);
          error_at(key.source(), fmt::format("unknown trunk axis '{}' in joint '{}'{}", key.str(),
                                             *name, suggestion(key.str(), axes)));
        }
      }
      for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
        const std::string_view axis = axis_name(kTrunkAxes[a]);
        const toml::node* value = gains->get(axis);
        if (value == nullptr) {
          error_at(node->source(),
                   fmt::format("joint '{}' has no coefficient for '{}'", *name, axis));
          continue;
        }
        if (const std::optional<double> gain = number(*value, axis, *name))
          coefficients_(row, static_cast<Eigen::Index>(a)) = *gain;
      }
    }

    const std::optional<double> min_deg = required_number(entry, kMinKey, *name);
    const std::optional<double> max_deg = required_number(entry, kMaxKey, *name);
    if (!min_deg || !max_deg) return;
    limits_[*index] = {*min_deg, *max_deg};
    if (*min_deg >= *max_deg) {
      error_at(entry.get(kMinKey)->source(),
               fmt::format("joint '{}': min_deg ({:g}) must be below max_deg ({:g})", *name,
                           *min_deg, *max_deg));
    } else if (*min_deg > 0.0 || *max_deg < 0.0) {
      error_at(entry.get(*min_deg > 0.0 ? kMinKey : kMaxKey)->source(),
               fmt::format("joint '{}': its limits [{:g}, {:g}] exclude 0, the joint's angle in "
                           "the neutral posture",
                           *name, *min_deg, *max_deg));
    }
  }

  std::optional<double> required_number(const toml::table& entry, std::string_view key,
                                        std::string_view joint) {
    const toml::node* node = entry.get(key);
    if (node == nullptr) {
      error_at(entry.source(), fmt::format("joint '{}' has no '{}'", joint, key));
      return std::nullopt;
    }
    return number(*node, key, joint);
  }

  /// A finite integer or floating-point value.
  std::optional<double> number(const toml::node& node, std::string_view key,
                               std::string_view joint) {
    std::optional<double> value;
    if (node.is_floating_point() || node.is_integer()) value = node.value<double>();
    if (!value) {
      error_at(node.source(), fmt::format("'{}' of joint '{}' must be a number", key, joint));
      return std::nullopt;
    }
    if (!std::isfinite(*value)) {
      error_at(node.source(),
               fmt::format("'{}' of joint '{}' must be a finite number", key, joint));
      return std::nullopt;
    }
    return value;
  }

  /// Every posture the clinical maxima allow (paper §2.4) must be within the joints' limits,
  /// else a valid therapy would be refused for a model error.
  void check_clinical_range(const LinearKinematicMap& map) {
    const JointLimits needed = map.range_over(kClinicalMaxima);
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const JointLimit& limit = limits_[j];
      if (limit.contains(needed[j].min_deg) && limit.contains(needed[j].max_deg)) continue;
      error_at(*defined_at_[j],
               fmt::format("joint '{}': the clinical maxima need [{:.1f}, {:.1f}] deg but its "
                           "limits are [{:g}, {:g}]",
                           kJointNames[j], needed[j].min_deg, needed[j].max_deg, limit.min_deg,
                           limit.max_deg));
    }
  }

  Diagnostic at(Severity severity, const toml::source_region& where, std::string message) const {
    Diagnostic d;
    d.severity = severity;
    d.path = path_;
    d.line = static_cast<std::uint32_t>(where.begin.line);
    d.column = static_cast<std::uint32_t>(where.begin.column);
    d.message = std::move(message);
    return d;
  }

  void error_at(const toml::source_region& where, std::string message, std::string note = {}) {
    Diagnostic d = at(Severity::error, where, std::move(message));
    if (!note.empty()) {
      Diagnostic n = d;
      n.severity = Severity::note;
      n.line = 0;
      n.column = 0;
      n.message = std::move(note);
      d.notes.push_back(std::move(n));
    }
    diagnostics_.push_back(std::move(d));
  }

  void error_at_file(std::string message) {
    Diagnostic d;
    d.path = path_;
    d.message = std::move(message);
    diagnostics_.push_back(std::move(d));
  }

  const std::string& path_;
  Diagnostics diagnostics_;
  KinematicCoefficients coefficients_ = KinematicCoefficients::Zero();
  JointLimits limits_{};
  std::array<std::optional<toml::source_region>, kJointCount> defined_at_{};
  std::vector<std::pair<std::string, toml::source_region>> unknown_;
};

}  // namespace

Result<LinearKinematicMap> parse_linear_kinematic_map(std::string_view toml,
                                                      const std::string& path) {
  return Loader{path}.run(toml);
}

Result<LinearKinematicMap> load_linear_kinematic_map(const std::filesystem::path& path) {
  const auto cannot_read = [&](std::string_view reason) {
    Diagnostic d;
    d.path = path.string();
    d.message = fmt::format("cannot read the kinematic map: {}", reason);
    return Result<LinearKinematicMap>::failure({std::move(d)});
  };
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) return cannot_read("it is a directory");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) return cannot_read(errno != 0 ? std::strerror(errno) : "cannot open it");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return cannot_read(std::strerror(errno));
  return parse_linear_kinematic_map(text.str(), path.string());
}

}  // namespace dorsa::engine
