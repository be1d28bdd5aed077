// The yield's thresholds, projection and abandon timer on synthetic pad forces; the plan clock's
// rate ceiling. Seeded randomized where a property holds for any input.
#include "engine/force/force_yield.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "engine/loop/plan_clock.hpp"

namespace dorsa::engine {
namespace {

constexpr double T = 0.01;

PadTorqueArms random_arms(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  PadTorqueArms a;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j)
      a(i, j) = u(rng);
  return a;
}

PostureJacobian random_jacobian(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PostureJacobian g;
  for (Eigen::Index i = 0; i < g.rows(); ++i)
    for (Eigen::Index j = 0; j < g.cols(); ++j)
      g(i, j) = u(rng);
  return g;
}

TEST(YieldExcess, ZeroInsideTheThresholdSignedBeyond) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> f(-80.0, 80.0), limit(10.0, 100.0);
  for (int trial = 0; trial < 200; ++trial) {
    PadForces force{}, lim{};
    for (std::size_t p = 0; p < kPadCount; ++p)
      force[p] = f(rng), lim[p] = limit(rng);
    const PadForces e = yield_excess_N(force, lim, 0.8);
    for (std::size_t p = 0; p < kPadCount; ++p) {
      const double threshold = 0.8 * lim[p];
      if (std::abs(force[p]) <= threshold)
        EXPECT_EQ(e[p], 0.0);
      else
        EXPECT_NEAR(e[p], force[p] - std::copysign(threshold, force[p]), 1e-12);
    }
  }
}

TEST(YieldExcess, WithShearTheMagnitudeCountsAlongTheNormalsSign) {
  const PadForces normal{-10.0, 30.0, 0.0, 0.0, 0.0, 0.0};
  const PadForces magnitude{40.0, 30.0, 0.0, 0.0, 0.0, 0.0};  // pad 1 mostly shear
  const PadForces e = yield_excess_N(normal, magnitude, uniform_pad_forces(40.0), 0.8);
  EXPECT_NEAR(e[0], -(40.0 - 32.0), 1e-12);
  EXPECT_EQ(e[1], 0.0);
}

TEST(GeneralizedForce, IsTheVirtualWorkOfThePadTorquesOverAPostureChange) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> f(-20.0, 20.0), d(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const PadTorqueArms arms = random_arms(rng);
    const PostureJacobian g = random_jacobian(rng);
    PadForces force{};
    Eigen::Matrix<double, 6, 1> fv;
    for (std::size_t p = 0; p < kPadCount; ++p)
      fv[static_cast<Eigen::Index>(p)] = force[p] = f(rng);
    const PostureVector q = generalized_force_N_m(force, arms, g);
    const PostureVector dpsi(d(rng), d(rng), d(rng));
    // Qᵀ δψ = τ_rᵀ δΘ with δΘ = (∂Θ/∂ψ) δψ and τ_r = arms · F (eq. 1).
    EXPECT_NEAR(q.dot(dpsi), (arms * fv).dot(g * dpsi), 1e-9);
  }
}

struct Pads {
  PadForces force{};
  PadForces limit = uniform_pad_forces(40.0);
  PadTorqueArms arms = PadTorqueArms::Zero();
  PostureJacobian jacobian = PostureJacobian::Zero();
  PadForces magnitude_N{};
  /// Normal-only cells: the magnitude is |normal|.
  ForceYieldInput input() {
    for (std::size_t p = 0; p < kPadCount; ++p)
      magnitude_N[p] = std::abs(force[p]);
    return {force, magnitude_N, limit, arms, jacobian, T};
  }
};

/// A shoulder pad whose force pushes flexion back: 0.45 m about flexion, joints move 1:1.
Pads flexion_pads() {
  Pads p;
  p.arms(0, 0) = -0.45;
  p.jacobian(0, 0) = 1.0;
  return p;
}

TEST(ForceYield, InsideTheThresholdTheReferenceIsExactlyThePlan) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> f(-31.9, 31.9);  // below 0.8 × 40 N
  ForceYield yield(ForceSettings{});
  Pads pads = flexion_pads();
  pads.arms = random_arms(rng);
  pads.jacobian = random_jacobian(rng);
  for (int k = 0; k < 2000; ++k) {
    for (double& v : pads.force)
      v = f(rng);
    const ForceYieldOutput out = yield.step(pads.input());
    ASSERT_FALSE(out.engaged);
    ASSERT_EQ(out.offset_deg.cwiseAbs().maxCoeff(), 0.0);
    ASSERT_EQ(out.velocity_deg_s.cwiseAbs().maxCoeff(), 0.0);
    ASSERT_EQ(out.rate_ceiling, 1.0);
    ASSERT_FALSE(out.abandon);
  }
  EXPECT_FALSE(yield.in_episode());
}

TEST(ForceYield, BeyondTheThresholdItGivesWayAgainstThePushAndSlowsThePlan) {
  ForceYield yield(ForceSettings{});
  Pads pads = flexion_pads();
  pads.force[0] = 36.0;  // 0.9 of 40 N: excess 4 N, ceiling (0.95 − 0.9) / 0.15
  ForceYieldOutput out;
  for (int k = 0; k < 100; ++k)
    out = yield.step(pads.input());
  EXPECT_TRUE(out.engaged);
  EXPECT_TRUE(yield.in_episode());
  EXPECT_LT(out.offset_deg[0], -1.0) << "flexion gives way against the pad's push";
  EXPECT_NEAR(out.rate_ceiling, (0.95 - 0.9) / (0.95 - 0.8), 1e-9);
  EXPECT_EQ(out.worst_pad, 0u);
  EXPECT_NEAR(out.worst_share, 0.9, 1e-12);
  // At the stall threshold the plan stands still.
  pads.force[0] = 38.5;
  EXPECT_EQ(yield.step(pads.input()).rate_ceiling, 0.0);
  // Released: the reference relaxes back onto the plan and the episode ends.
  pads.force[0] = 10.0;
  for (int k = 0; k < 10000 && yield.in_episode(); ++k)
    out = yield.step(pads.input());
  EXPECT_FALSE(yield.in_episode());
  EXPECT_LT(std::abs(out.offset_deg[0]), 0.05);
  EXPECT_EQ(out.rate_ceiling, 1.0);
}

TEST(ForceYield, HeldAtTheStallLongerThanTheSettingAbandonsOnce) {
  ForceSettings settings;
  settings.abandon_after_s = 2.0;
  ForceYield yield(settings);
  Pads pads = flexion_pads();
  pads.force[0] = 39.0;
  int abandons = 0;
  double abandoned_at_s = -1.0;
  for (int k = 0; k < 500; ++k) {
    const ForceYieldOutput out = yield.step(pads.input());
    if (out.abandon) ++abandons, abandoned_at_s = (k + 1) * T;
  }
  EXPECT_EQ(abandons, 1);
  EXPECT_NEAR(abandoned_at_s, 2.0 + T, 1.5 * T);
}

TEST(ForceYield, ForcesFallingUnderTheYieldThresholdRestartTheHeldTime) {
  ForceSettings settings;
  settings.abandon_after_s = 2.0;
  ForceYield yield(settings);
  Pads pads = flexion_pads();
  for (int cycle = 0; cycle < 10; ++cycle) {
    pads.force[0] = 39.0;  // 1.5 s held …
    for (int k = 0; k < 150; ++k)
      ASSERT_FALSE(yield.step(pads.input()).abandon);
    pads.force[0] = 20.0;  // … then released: the timer starts afresh
    ASSERT_EQ(yield.step(pads.input()).held_s, 0.0);
  }
}

TEST(ForceYield, OffSettingsLeaveThePlanAlone) {
  ForceSettings settings;
  settings.yield = false;
  ForceYield yield(settings);
  Pads pads = flexion_pads();
  pads.force[0] = 45.0;
  const ForceYieldOutput out = yield.step(pads.input());
  EXPECT_EQ(out.offset_deg.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(out.rate_ceiling, 1.0);
  EXPECT_NEAR(out.worst_N, 45.0, 1e-12);
}

TEST(PlanClock, ARateCeilingIsReachedSmoothlyAndLiftedAgain) {
  PlanClock clock(1.0);
  for (int k = 0; k < 10; ++k)
    clock.advance(T);
  ASSERT_EQ(clock.rate(), 1.0);
  clock.set_rate_ceiling(0.3);
  double previous = clock.rate();
  for (int k = 0; k < 300; ++k) {
    clock.advance(T);
    // The rate changes by at most the smoothstep's steepest slope (1.5 / ramp) per second.
    ASSERT_LE(std::abs(clock.rate() - previous), 1.5 * T + 1e-12);
    previous = clock.rate();
  }
  EXPECT_NEAR(clock.rate(), 0.3, 1e-9);
  EXPECT_EQ(clock.rate_derivative_per_s(), 0.0);
  clock.set_rate_ceiling(1.0);
  for (int k = 0; k < 200; ++k)
    clock.advance(T);
  EXPECT_EQ(clock.rate(), 1.0);
}

TEST(PlanClock, RestartAtContinuesFromRest) {
  PlanClock clock(1.0);
  for (int k = 0; k < 50; ++k)
    clock.advance(T);
  clock.restart_at(12.0);
  EXPECT_EQ(clock.plan_time_s(), 12.0);
  EXPECT_EQ(clock.rate(), 0.0);
  clock.advance(T);
  EXPECT_EQ(clock.plan_time_s(), 12.0) << "halted until asked to run";
  clock.set_running(true);
  clock.advance(T);
  EXPECT_GT(clock.plan_time_s(), 12.0);
  EXPECT_LT(clock.plan_time_s(), 12.0 + T);
}

}  // namespace
}  // namespace dorsa::engine
