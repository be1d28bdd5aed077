// The linear kinematic map of models/kinematic-map.toml: each joint moves a fixed number of
// degrees per degree of each trunk axis (docs/kinematics.md). Neutral maps to all joints at 0,
// as the orthosis model is built (models/orthosis.xml).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "dsl/plan/diagnostic.hpp"
#include "dsl/plan/joints.hpp"
#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/posture.hpp"

namespace dorsa::engine {

/// Degrees of joint (rows, kJointNames order) per degree of trunk axis (columns, TrunkAxis
/// order: flexion, side flexion, rotation). 69 doubles: Eigen imposes no alignment on it.
using KinematicCoefficients =
    Eigen::Matrix<double, static_cast<int>(kJointCount), static_cast<int>(kTrunkAxisCount)>;

/// The file name of the map inside the models folder.
inline constexpr std::string_view kKinematicMapFileName = "kinematic-map.toml";

/// Q(posture) = C·[flexion, side flexion, rotation]ᵀ.
class LinearKinematicMap final : public KinematicMap {
 public:
  LinearKinematicMap(const KinematicCoefficients& deg_per_deg, const JointLimits& limits);

  [[nodiscard]] JointVector joints_deg(const TrunkPosture& posture) const override;
  [[nodiscard]] const JointLimits& limits() const override { return limits_; }
  [[nodiscard]] bool affine() const override { return true; }

  [[nodiscard]] const KinematicCoefficients& coefficients() const { return deg_per_deg_; }

  /// Each joint's range over every posture within `maxima` (attained at the corners of the
  /// posture box, Q being linear).
  [[nodiscard]] JointLimits range_over(const PostureMaxima& maxima) const;

 private:
  KinematicCoefficients deg_per_deg_;
  JointLimits limits_;
};

/// Parses the TOML text of a kinematic map; `path` names the file in the diagnostics. Every
/// joint must appear exactly once, with all three coefficients and limits that contain 0 and
/// every joint angle the clinical maxima (kClinicalMaxima) can ask for.
[[nodiscard]] Result<LinearKinematicMap> parse_linear_kinematic_map(std::string_view toml,
                                                                    const std::string& path);

/// Reads and parses a kinematic map file. A file that cannot be read gives one diagnostic at
/// line 0 whose message starts with "cannot read".
[[nodiscard]] Result<LinearKinematicMap> load_linear_kinematic_map(
    const std::filesystem::path& path);

}  // namespace dorsa::engine
