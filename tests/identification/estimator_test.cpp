// The estimator of eq. 5 on synthetic data with a known trunk: seeded randomized trunks and
// movements, the sensors' quantization and noise; the linear map of models/ as the posture's map.
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "engine/identification/identification.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"

namespace dorsa::engine {
namespace {

constexpr double kT = 0.01;

LinearKinematicMap load_map() {
  auto map = load_linear_kinematic_map(std::filesystem::path(DORSA_SOURCE_DIR) / "models" /
                                       std::string(kKinematicMapFileName));
  EXPECT_TRUE(map.ok());
  return std::move(*map.value);
}

/// A known trunk per axis (eq. 4 with φ_s = 0): resistance = K ψ + C ψ' + M ψ'' + offset.
struct Trunk {
  Eigen::Vector3d stiffness, damping, inertia, offset;
};

/// Cosine ramps between random postures with holds between them, analytic derivatives.
class Movements {
 public:
  Movements(std::mt19937& rng, const std::array<double, 3>& amplitude_deg) : rng_(rng) {
    amplitude_ = amplitude_deg;
    next();
  }
  void at(double t, Eigen::Vector3d& p, Eigen::Vector3d& v, Eigen::Vector3d& a) {
    while (t >= start_ + move_s_ + hold_s_)
      next();
    const double s = std::min(1.0, (t - start_) / move_s_);
    const Eigen::Vector3d d = to_ - from_;
    const double w = std::numbers::pi / move_s_;
    p = from_ + d * 0.5 * (1.0 - std::cos(std::numbers::pi * s));
    v = s < 1.0 ? Eigen::Vector3d(d * 0.5 * w * std::sin(std::numbers::pi * s))
                : Eigen::Vector3d::Zero();
    a = s < 1.0 ? Eigen::Vector3d(d * 0.5 * w * w * std::cos(std::numbers::pi * s))
                : Eigen::Vector3d::Zero();
  }

 private:
  void next() {
    start_ += move_s_ + hold_s_;
    from_ = to_;
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 3; ++i)
      to_[i] = amplitude_[static_cast<std::size_t>(i)] * u(rng_);
    move_s_ = std::uniform_real_distribution<double>(2.5, 8.0)(rng_);
    hold_s_ = std::uniform_real_distribution<double>(0.5, 3.0)(rng_);
  }
  std::mt19937& rng_;
  std::array<double, 3> amplitude_{};
  Eigen::Vector3d from_ = Eigen::Vector3d::Zero(), to_ = Eigen::Vector3d::Zero();
  double start_ = 0.0, move_s_ = 0.0, hold_s_ = 0.0;
};

/// Drives the estimator for `seconds`: joints from the map with 0.1° quantization and noise,
/// τ_r the minimum-norm joint torques whose axis moments are the trunk's resistance (plus noise
/// of `torque_noise_N_m` RMS on every joint).
void drive(TrunkImpedanceEstimator& estimator, const LinearKinematicMap& map, Movements& movements,
           const Trunk& trunk, double from_s, double seconds, std::mt19937& rng,
           double torque_noise_N_m) {
  const PostureJacobian jacobian = posture_jacobian(map, kNeutral);
  const Eigen::Matrix<double, kJointCount, 3> lift =
      jacobian * (jacobian.transpose() * jacobian).inverse();
  std::normal_distribution<double> noise(0.0, 1.0);
  Eigen::Vector3d p, v, a;
  for (double t = from_s; t < from_s + seconds; t += kT) {
    movements.at(t, p, v, a);
    JointVector q = map.joints_deg(TrunkPosture{p[0], p[1], p[2]});
    for (Eigen::Index j = 0; j < q.size(); ++j)
      q[j] = 0.1 * std::round(q[j] / 0.1 + 0.5 * noise(rng));
    const Eigen::Vector3d resistance = trunk.stiffness.cwiseProduct(p) +
                                       trunk.damping.cwiseProduct(v) +
                                       trunk.inertia.cwiseProduct(a) + trunk.offset;
    JointVector tau = -lift * resistance;
    for (Eigen::Index j = 0; j < tau.size(); ++j)
      tau[j] += torque_noise_N_m * noise(rng);
    estimator.update({q, tau, true});
  }
}

TrunkImpedanceEstimator make_estimator(const KinematicMap& map,
                                       IdentificationSettings settings = {}) {
  auto made = TrunkImpedanceEstimator::make(map, settings, kT);
  EXPECT_TRUE(made.ok());
  return std::move(*made.value);
}

TEST(ForgettingLeastSquares, RecoversKnownParametersUnderNoise) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d truth(n(rng), 5.0 * n(rng), 0.1 * n(rng));
    ForgettingLeastSquares<3> fit(0.999, 1e4);
    for (int k = 0; k < 5000; ++k) {
      const Eigen::Vector3d phi(n(rng), n(rng), 1.0);
      fit.update(phi, truth.dot(phi) + 0.05 * n(rng));
    }
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(fit.parameters()[i], truth[i], 5.0 * fit.standard_error(i) + 1e-9);
      EXPECT_LT(fit.standard_error(i), 0.01);
    }
  }
}

TEST(ForgettingLeastSquares, CovarianceStaysBoundedWithoutExcitation) {
  ForgettingLeastSquares<2> fit(0.99, 1.0);
  for (int k = 0; k < 200000; ++k)
    fit.update(Eigen::Vector2d(0.0, 1.0), 3.0);
  EXPECT_LE(fit.covariance().trace(), 2.0 + 1e-9);
  EXPECT_TRUE(fit.parameters().allFinite());
  EXPECT_NEAR(fit.parameters()[1], 3.0, 1e-4);
}

// Seeded randomized trunks over the range of the project's bodies (dummies 0.05 N·m/deg to
// volunteers 1 N·m/deg), randomized movements: K within 5 %, damping within 25 % where the trunk
// has enough of it to matter against the noise.
TEST(TrunkImpedanceEstimator, RecoversKnownStiffnessAndDampingUnderNoise) {
  const LinearKinematicMap map = load_map();
  for (unsigned seed = 1; seed <= 8; ++seed) {
    SCOPED_TRACE(seed);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> k(0.05, 1.0), ratio(0.1, 0.3), m(0.0, 0.08),
        offset(-2.0, 2.0);
    Trunk trunk;
    for (int i = 0; i < 3; ++i) {
      trunk.stiffness[i] = k(rng);
      trunk.damping[i] = ratio(rng) * trunk.stiffness[i];
      trunk.inertia[i] = m(rng);
      trunk.offset[i] = offset(rng);
    }
    TrunkImpedanceEstimator estimator = make_estimator(map);
    Movements movements(rng, {30.0, 15.0, 15.0});
    drive(estimator, map, movements, trunk, 0.0, 180.0, rng, 0.05);
    for (std::size_t a = 0; a < 3; ++a) {
      const AxisImpedance& axis = estimator.axes()[a];
      const auto i = static_cast<Eigen::Index>(a);
      ASSERT_EQ(axis.state, AxisIdentification::identified);
      EXPECT_NEAR(axis.stiffness_N_m_per_deg, trunk.stiffness[i], 0.05 * trunk.stiffness[i]);
      EXPECT_LT(axis.stiffness_se_N_m_per_deg, 0.05 * trunk.stiffness[i]);
      if (!std::isnan(axis.damping_N_m_s_per_deg)) {
        EXPECT_NEAR(axis.damping_N_m_s_per_deg, trunk.damping[i], 0.25 * trunk.damping[i]);
      }
    }
  }
}

// Eq. 5's forgetting: a trunk that stiffens by half tracks the new stiffness within a few of the
// fit's memories (1/λ), and not before the data say so.
TEST(TrunkImpedanceEstimator, ForgettingTracksAStepChange) {
  const LinearKinematicMap map = load_map();
  std::mt19937 rng(7);
  IdentificationSettings settings;
  settings.forgetting_rate_per_s = 1.0 / 20.0;
  TrunkImpedanceEstimator estimator = make_estimator(map, settings);
  Trunk trunk{{0.3, 0.6, 0.4}, {0.05, 0.1, 0.05}, {0.02, 0.02, 0.01}, {0.5, -0.3, 0.2}};
  Movements movements(rng, {30.0, 15.0, 15.0});
  drive(estimator, map, movements, trunk, 0.0, 120.0, rng, 0.05);
  for (std::size_t a = 0; a < 3; ++a)
    EXPECT_NEAR(estimator.axes()[a].stiffness_N_m_per_deg, trunk.stiffness[a],
                0.05 * trunk.stiffness[a]);
  const Eigen::Vector3d before = trunk.stiffness;
  trunk.stiffness *= 1.5;
  drive(estimator, map, movements, trunk, 120.0, 2.0, rng, 0.05);
  for (std::size_t a = 0; a < 3; ++a)  // two seconds in: still nearer the old value
    EXPECT_LT(estimator.axes()[a].stiffness_N_m_per_deg, 1.25 * before[a]);
  drive(estimator, map, movements, trunk, 122.0, 100.0, rng, 0.05);  // five memories
  for (std::size_t a = 0; a < 3; ++a)
    EXPECT_NEAR(estimator.axes()[a].stiffness_N_m_per_deg, trunk.stiffness[a],
                0.05 * trunk.stiffness[a]);
}

// A therapy without rotation: the rotation axis reports nothing, not a figure fitted to noise,
// and its covariance does not wind up over a long session.
TEST(TrunkImpedanceEstimator, AnAxisNotExcitedReportsNothing) {
  const LinearKinematicMap map = load_map();
  std::mt19937 rng(3);
  TrunkImpedanceEstimator estimator = make_estimator(map);
  const Trunk trunk{{0.3, 0.6, 0.4}, {0.05, 0.1, 0.05}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};
  Movements movements(rng, {30.0, 15.0, 0.3});
  drive(estimator, map, movements, trunk, 0.0, 600.0, rng, 0.05);
  const AxisImpedance& rotation = estimator.axes()[2];
  EXPECT_EQ(rotation.state, AxisIdentification::not_excited);
  EXPECT_TRUE(std::isnan(rotation.stiffness_N_m_per_deg));
  EXPECT_LT(rotation.excursion_deg(), 1.0);
  EXPECT_EQ(estimator.axes()[0].state, AxisIdentification::identified);
  EXPECT_EQ(estimator.axes()[1].state, AxisIdentification::identified);
  EXPECT_NEAR(estimator.axes()[0].stiffness_N_m_per_deg, 0.3, 0.015);
}

// The measured posture is the column's joints read back through the map.
TEST(TrunkImpedanceEstimator, ReadsThePostureOffTheColumn) {
  const LinearKinematicMap map = load_map();
  TrunkImpedanceEstimator estimator = make_estimator(map);
  const TrunkPosture p{37.0, -12.0, 9.0};
  const JointVector tau = JointVector::Zero();
  estimator.update({map.joints_deg(p), tau, false});
  EXPECT_NEAR(estimator.posture().flexion_deg, 37.0, 1e-9);
  EXPECT_NEAR(estimator.posture().side_flexion_deg, -12.0, 1e-9);
  EXPECT_NEAR(estimator.posture().rotation_deg, 9.0, 1e-9);
  EXPECT_EQ(estimator.axes()[0].state, AxisIdentification::not_excited);  // invalid: not fitted
}

TEST(IdentificationSettings, ReadsKeysAndRejectsMistakes) {
  const auto ok = parse_identification_settings(
      "[identification]\nforgetting_rate_per_s = 0.05\nmin_excursion_deg = 3.0\n", "x.toml");
  ASSERT_TRUE(ok.ok());
  EXPECT_DOUBLE_EQ(ok.value->forgetting_rate_per_s, 0.05);
  EXPECT_DOUBLE_EQ(ok.value->min_excursion_deg, 3.0);
  EXPECT_DOUBLE_EQ(ok.value->filter_cutoff_Hz, IdentificationSettings{}.filter_cutoff_Hz);
  const auto unknown =
      parse_identification_settings("[identification]\nforgeting_rate_per_s = 0.05\n", "x.toml");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.diagnostics.front().line, 2u);
  const auto range =
      parse_identification_settings("[identification]\nmin_excursion_deg = 0.0\n", "x.toml");
  ASSERT_FALSE(range.ok());
  EXPECT_NE(range.diagnostics.front().message.find("min_excursion_deg"), std::string::npos);
}

TEST(IdentificationSettings, TheShippedFileReads) {
  const auto shipped =
      load_identification_settings(std::filesystem::path(DORSA_SOURCE_DIR) / "models" /
                                   std::string(kIdentificationSettingsFile));
  ASSERT_TRUE(shipped.ok()) << (shipped.diagnostics.empty() ? "" : shipped.diagnostics[0].message);
}

}  // namespace
}  // namespace dorsa::engine
