// Eq. 4 by backward Euler on synthetic forces, seeded randomized parameters.
#include "engine/force/impedance_yield.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace dorsa::engine {
namespace {

constexpr double T = 0.01;

ImpedanceParameters random_parameters(std::mt19937_64& rng, bool overdamped) {
  std::uniform_real_distribution<double> m(0.0, 0.05), k(0.01, 2.0);
  ImpedanceParameters p;
  p.inertia_N_m_s2_per_deg = m(rng);
  p.stiffness_N_m_per_deg = k(rng);
  const double critical = 2.0 * std::sqrt(p.stiffness_N_m_per_deg * p.inertia_N_m_s2_per_deg);
  std::uniform_real_distribution<double> zeta(overdamped ? 1.0 : 0.1, overdamped ? 3.0 : 1.0);
  p.damping_N_m_s_per_deg = std::max(0.01, zeta(rng) * critical);
  return p;
}

TEST(ImpedanceYield, AConstantForceSettlesAtForceOverStiffness) {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> f(-5.0, 5.0);
  for (int trial = 0; trial < 50; ++trial) {
    const ImpedanceParameters p = random_parameters(rng, trial % 2 == 0);
    ImpedanceYield yield(p, 1e6);
    const PostureVector force(f(rng), f(rng), f(rng));
    // Long enough for the slowest mode: C/K or M/C, whichever is longer, times 20.
    const double slowest_s = std::max(p.damping_N_m_s_per_deg / p.stiffness_N_m_per_deg,
                                      p.inertia_N_m_s2_per_deg / p.damping_N_m_s_per_deg);
    for (int k = 0; k < static_cast<int>(20.0 * slowest_s / T) + 100; ++k)
      yield.step(force, T);
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(yield.state().offset_deg[a], force[a] / p.stiffness_N_m_per_deg,
                  1e-3 * (1.0 + std::abs(force[a] / p.stiffness_N_m_per_deg)))
          << "trial " << trial << " axis " << a;
  }
}

TEST(ImpedanceYield, OverdampedItGivesWayAndRelaxesWithoutOvershootOrJump) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 30; ++trial) {
    const ImpedanceParameters p = random_parameters(rng, true);
    ImpedanceYield yield(p, 1e6);
    const PostureVector force(-2.0, 1.0, 0.5);
    // Held until settled (at rest under the force), so that the release starts from rest.
    const double slowest_s = std::max(p.damping_N_m_s_per_deg / p.stiffness_N_m_per_deg,
                                      p.inertia_N_m_s2_per_deg / p.damping_N_m_s_per_deg);
    for (int k = 0; k < static_cast<int>(30.0 * slowest_s / T) + 100; ++k)
      yield.step(force, T);
    const PostureVector given = yield.state().offset_deg;
    EXPECT_LT(given[0], 0.0);
    // The force is gone: Δ returns to 0 monotonically (no sign change), and never steps by more
    // than its own rate allows.
    PostureVector previous = given;
    for (int k = 0; k < 20000; ++k) {
      yield.step(PostureVector::Zero(), T);
      const PostureVector now = yield.state().offset_deg;
      for (int a = 0; a < 3; ++a) {
        ASSERT_LE(std::abs(now[a]), std::abs(previous[a]) + 1e-12) << "trial " << trial;
        ASSERT_GE(now[a] * given[a], -1e-12) << "overshoot through 0, trial " << trial;
        ASSERT_NEAR(now[a] - previous[a], T * yield.state().rate_deg_s[a], 1e-12);
      }
      previous = now;
    }
    EXPECT_TRUE(yield.at_rest(1e-3, 1e-3)) << "trial " << trial;
  }
}

TEST(ImpedanceYield, BackwardEulerStaysStableForAStiffChoice) {
  // K T / C = 50 and M = 0: forward Euler would diverge; backward Euler settles.
  ImpedanceYield yield({0.0, 0.01, 50.0}, 1e6);
  for (int k = 0; k < 100; ++k)
    yield.step(PostureVector(1.0, 0.0, 0.0), T);
  EXPECT_NEAR(yield.state().offset_deg[0], 1.0 / 50.0, 1e-9);
  EXPECT_TRUE(std::isfinite(yield.state().rate_deg_s[0]));
}

TEST(ImpedanceYield, TheBoundStopsTheAxis) {
  ImpedanceYield yield({0.01, 0.2, 0.1}, 3.0);
  bool bounded = false;
  for (int k = 0; k < 1000; ++k)
    bounded = yield.step(PostureVector(5.0, -5.0, 0.0), T) || bounded;
  EXPECT_TRUE(bounded);
  EXPECT_DOUBLE_EQ(yield.state().offset_deg[0], 3.0);
  EXPECT_DOUBLE_EQ(yield.state().offset_deg[1], -3.0);
  EXPECT_DOUBLE_EQ(yield.state().rate_deg_s[0], 0.0);
  EXPECT_DOUBLE_EQ(yield.state().offset_deg[2], 0.0);
  yield.reset();
  EXPECT_TRUE(yield.at_rest(1e-12, 1e-12));
}

}  // namespace
}  // namespace dorsa::engine
