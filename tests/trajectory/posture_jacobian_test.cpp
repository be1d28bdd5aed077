// ∂Θ/∂ψ by central differences, on the shipped linear map (exact) and on a pad-keeping map
// (curved, so the differences carry an error of second order in the step).
#include "engine/trajectory/posture_jacobian.hpp"

#include <filesystem>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "engine/trajectory/linear_kinematic_map.hpp"
#include "tests/trajectory/pad_keeping_map.hpp"

namespace dorsa::engine {
namespace {

LinearKinematicMap shipped_map() {
  Result<LinearKinematicMap> result = load_linear_kinematic_map(
      std::filesystem::path(DORSA_SOURCE_DIR) / "models" / kKinematicMapFileName);
  if (!result.ok()) throw std::runtime_error(result.diagnostics.at(0).message);
  return *result.value;
}

TrunkPosture random_posture(std::mt19937& random, double half_range_deg) {
  std::uniform_real_distribution<double> angle(-half_range_deg, half_range_deg);
  return TrunkPosture{angle(random), angle(random), angle(random)};
}

Eigen::Vector3d as_vector(const TrunkPosture& p) {
  return {p.flexion_deg, p.side_flexion_deg, p.rotation_deg};
}

TEST(PostureJacobian, OfTheLinearMapPredictsAnyStepExactly) {
  const LinearKinematicMap map = shipped_map();
  std::mt19937 random(7);
  for (int trial = 0; trial < 50; ++trial) {
    const TrunkPosture at = random_posture(random, 30.0);
    const TrunkPosture step = random_posture(random, 15.0);
    const TrunkPosture to{at.flexion_deg + step.flexion_deg,
                          at.side_flexion_deg + step.side_flexion_deg,
                          at.rotation_deg + step.rotation_deg};
    const JointVector predicted = map.joints_deg(at) + posture_jacobian(map, at) * as_vector(step);
    EXPECT_LT((predicted - map.joints_deg(to)).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
  }
}

TEST(PostureJacobian, OfACurvedMapIsItsTangent) {
  const test::PadKeepingMap map;
  std::mt19937 random(11);
  for (int trial = 0; trial < 20; ++trial) {
    const TrunkPosture at = random_posture(random, 25.0);
    const PostureJacobian jacobian = posture_jacobian(map, at);
    // A first-order prediction misses by O(h²): shrinking h tenfold shrinks the miss a
    // hundredfold, which a wrong column (an O(h) miss) cannot do.
    const auto miss = [&](double h_deg) {
      const Eigen::Vector3d direction(0.6, -0.48, 0.64);
      const TrunkPosture to{at.flexion_deg + h_deg * direction.x(),
                            at.side_flexion_deg + h_deg * direction.y(),
                            at.rotation_deg + h_deg * direction.z()};
      return (map.joints_deg(at) + jacobian * (h_deg * direction) - map.joints_deg(to))
          .cwiseAbs()
          .maxCoeff();
    };
    const double coarse = miss(2.0);
    const double fine = miss(0.2);
    EXPECT_GT(coarse, 0.0) << "the map is curved: a first-order step cannot be exact";
    EXPECT_LT(fine, coarse / 30.0) << "trial " << trial;
  }
}

TEST(PostureJacobian, AxisTorquesDoTheSameVirtualWorkAsTheJointTorques) {
  const test::PadKeepingMap map;
  std::mt19937 random(13);
  std::normal_distribution<double> torque(0.0, 5.0);
  for (int trial = 0; trial < 20; ++trial) {
    const TrunkPosture at = random_posture(random, 20.0);
    const PostureJacobian jacobian = posture_jacobian(map, at);
    JointVector tau;
    for (Eigen::Index i = 0; i < tau.size(); ++i)
      tau[i] = torque(random);
    const Eigen::Vector3d step = as_vector(random_posture(random, 1.0));
    EXPECT_NEAR(axis_torques_N_m(jacobian, tau).dot(step), tau.dot(jacobian * step), 1e-9);
  }
}

}  // namespace
}  // namespace dorsa::engine
