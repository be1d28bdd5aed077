// The twisting controller (eq. 11 / 30, ERRATA): the explicit law, and the implicit one of
// Huber, Acary & Brogliato (CDC 2014), whose case analysis is checked against the inclusion it
// solves for random inputs (rapidcheck, seeded by RC_PARAMS) and against an independent solver.
#include "engine/control/twisting_controller.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

namespace dorsa::engine {
namespace {

constexpr TwistingGains kGains{70.0, 35.0};

TEST(ExplicitTwisting, IsMinusR1SignEMinusR2SignRate) {
  EXPECT_EQ(explicit_twisting(1.0, 1.0, kGains), -105.0);
  EXPECT_EQ(explicit_twisting(1.0, -1.0, kGains), -35.0);
  EXPECT_EQ(explicit_twisting(-1.0, 1.0, kGains), 35.0);
  EXPECT_EQ(explicit_twisting(-2.0, -0.1, kGains), 105.0);
  // sign(0) = 0
  EXPECT_EQ(explicit_twisting(0.0, 0.0, kGains), 0.0);
  EXPECT_EQ(explicit_twisting(0.0, 3.0, kGains), -35.0);
  EXPECT_EQ(explicit_twisting(3.0, 0.0, kGains), -70.0);
}

/// The multivalued right side, for checking: with a = e + T v + T² u/2 and b = v + T u,
/// is 0 ∈ u + r1 Sgn(a) + r2 Sgn(b)? A predicted quantity within `tol` of 0 counts as 0.
bool satisfies_inclusion(double e, double v, double u, TwistingGains g, double T) {
  const double a = e + T * v + T * T * u / 2.0;
  const double b = v + T * u;
  const double scale_a = std::abs(e) + std::abs(T * v) + std::abs(T * T * u / 2.0);
  const double scale_b = std::abs(v) + std::abs(T * u);
  const double tol_a = 1e-12 * scale_a + 1e-300;
  const double tol_b = 1e-12 * scale_b + 1e-300;
  const double tol_u = 1e-9 * (std::abs(u) + g.r1 + g.r2);
  const bool a_free = std::abs(a) <= tol_a;
  const bool b_free = std::abs(b) <= tol_b;
  const double sa = a > 0 ? 1.0 : -1.0;
  const double sb = b > 0 ? 1.0 : -1.0;
  if (!a_free && !b_free) return std::abs(u + g.r1 * sa + g.r2 * sb) <= tol_u;
  if (a_free && !b_free) return std::abs(u + g.r2 * sb) <= g.r1 + tol_u;
  if (!a_free && b_free) return std::abs(u + g.r1 * sa) <= g.r2 + tol_u;
  return std::abs(u) <= g.r1 + g.r2 + tol_u;
}

/// An independent solver: bisection on the monotone G(u) = u + r1 sgn(a(u)) + r2 sgn(b(u)) over
/// [−r1 − r2, r1 + r2], where its zero must lie.
double bisect(double e, double v, TwistingGains g, double T) {
  const auto G = [&](double u) {
    const double a = e + T * v + T * T * u / 2.0;
    const double b = v + T * u;
    return u + g.r1 * ((a > 0) - (a < 0)) + g.r2 * ((b > 0) - (b < 0));
  };
  double lo = -(g.r1 + g.r2) - 1.0, hi = g.r1 + g.r2 + 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (G(mid) < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// Random inputs from every regime: far from the origin (regular cases), on and near the
/// predicted switching lines (sliding cases), exactly at the origin.
rc::Gen<double> state_value() {
  return rc::gen::oneOf(
      rc::gen::just(0.0),
      rc::gen::map(rc::gen::inRange(-1000000, 1000000), [](int x) { return x * 1e-6; }),
      rc::gen::map(rc::gen::inRange(-1000000, 1000000), [](int x) { return x * 1e-2; }),
      rc::gen::map(rc::gen::inRange(-1000, 1000), [](int x) { return x * 1e-9; }));
}

struct Case {
  double e, v, T;
  TwistingGains g{};
};

rc::Gen<Case> cases() {
  return rc::gen::apply(
      [](double e, double v, int t_index, int r2_milli, int gap_milli, bool on_line_a,
         bool on_line_b) {
        const double T = t_index == 0 ? 0.001 : t_index == 1 ? 0.01 : 0.1;
        const TwistingGains g{r2_milli * 1e-3 + gap_milli * 1e-3, r2_milli * 1e-3};
        // Put the state where a sliding case applies: the prediction a or b vanishes for a
        // u inside the gains' range.
        if (on_line_b) v = -T * std::clamp(e, -(g.r1 + g.r2), g.r1 + g.r2);
        if (on_line_a) e = -T * v - T * T * std::clamp(v, -g.r1, g.r1) / 2.0;
        return Case{e, v, T, g};
      },
      state_value(), state_value(), rc::gen::inRange(0, 3), rc::gen::inRange(1, 200000),
      rc::gen::inRange(1, 200000), rc::gen::arbitrary<bool>(), rc::gen::arbitrary<bool>());
}

RC_GTEST_PROP(ImplicitTwisting, SolvesTheInclusion, ()) {
  const Case c = *cases();
  const double u = implicit_twisting(c.e, c.v, c.g, c.T);
  const double u_a = -2.0 * (c.e + c.T * c.v) / (c.T * c.T);
  const double u_b = -c.v / c.T;
  RC_CLASSIFY(u == u_a || u == u_b, "sliding case");
  RC_CLASSIFY(u != u_a && u != u_b, "regular case");
  RC_ASSERT(std::isfinite(u));
  RC_ASSERT(std::abs(u) <= c.g.r1 + c.g.r2);
  RC_ASSERT(satisfies_inclusion(c.e, c.v, u, c.g, c.T));
}

RC_GTEST_PROP(ImplicitTwisting, IsTheUniqueSolution, ()) {
  // G is strictly increasing, so its zero is unique: an independent bisection finds the same u.
  const Case c = *cases();
  const double u = implicit_twisting(c.e, c.v, c.g, c.T);
  RC_ASSERT(std::abs(u - bisect(c.e, c.v, c.g, c.T)) <= 1e-9 * (1.0 + c.g.r1 + c.g.r2));
}

RC_GTEST_PROP(ImplicitTwisting, IsOddInTheState, ()) {
  const Case c = *cases();
  RC_ASSERT(implicit_twisting(-c.e, -c.v, c.g, c.T) == -implicit_twisting(c.e, c.v, c.g, c.T));
}

RC_GTEST_PROP(ImplicitTwisting, IsLipschitzInTheState, ()) {
  // u solves 0 ∈ u + r1 Sgn(u − u_a) + r2 Sgn(u − u_b) with u_a = −2(e + T v)/T², u_b = −v/T;
  // G has slope ≥ 1, so u moves by at most max(|Δu_a|, |Δu_b|): continuous, no jump anywhere.
  const Case c = *cases();
  const double de = *rc::gen::map(rc::gen::inRange(-1000, 1000), [](int x) { return x * 1e-7; });
  const double dv = *rc::gen::map(rc::gen::inRange(-1000, 1000), [](int x) { return x * 1e-5; });
  const double T = c.T;
  const double du_a = std::abs(2.0 * (de + T * dv) / (T * T));
  const double du_b = std::abs(dv / T);
  const double u1 = implicit_twisting(c.e, c.v, c.g, T);
  const double u2 = implicit_twisting(c.e + de, c.v + dv, c.g, T);
  RC_ASSERT(std::abs(u2 - u1) <= std::max(du_a, du_b) + 1e-9 * (1.0 + c.g.r1 + c.g.r2));
}

TEST(ImplicitTwisting, AgreesWithTheExplicitLawFarFromTheSwitchingLines) {
  // Large error, the velocity a step of u cannot reverse: the regular case, −r1 − r2.
  EXPECT_DOUBLE_EQ(implicit_twisting(10.0, 5.0, kGains, 0.01), -105.0);
  EXPECT_DOUBLE_EQ(implicit_twisting(-10.0, -5.0, kGains, 0.01), 105.0);
  // Error ahead, velocity towards the reference: r1 − r2 against the error, as the explicit law.
  EXPECT_DOUBLE_EQ(implicit_twisting(10.0, -5.0, kGains, 0.01), -35.0);
}

TEST(ImplicitTwisting, StopsTheVelocityInsteadOfOvershootingIt) {
  // v = 1 would reverse under the explicit −r1 − r2 in one step (T·105 = 1.05 > 1), and −r1 + r2
  // would not stop it: the implicit law brings the predicted velocity to exactly 0 (sliding on
  // ė + T u = 0) with u = −v/T.
  EXPECT_DOUBLE_EQ(implicit_twisting(10.0, 1.0, kGains, 0.01), -100.0);
  // v = 0.1 is stopped by less than r1 − r2 would give: the regular case (+, −), −r1 + r2.
  EXPECT_DOUBLE_EQ(implicit_twisting(10.0, 0.1, kGains, 0.01), -35.0);
}

TEST(ImplicitTwisting, VanishesContinuouslyAtTheOrigin) {
  EXPECT_EQ(implicit_twisting(0.0, 0.0, kGains, 0.01), 0.0);
  // A tiny error asks for a tiny command (the explicit law would give −r1 = −70).
  const double u = implicit_twisting(1e-9, 0.0, kGains, 0.01);
  EXPECT_LT(std::abs(u), 1e-4);
  EXPECT_TRUE(satisfies_inclusion(1e-9, 0.0, u, kGains, 0.01));
}

// On the exact double integrator (zero-order hold), from e = 1: the explicit law chatters at
// full gain forever; the implicit law of the ERRATA's form brings the error to exactly 0 and
// then holds it there, its command reduced to a two-cycle that only alternates a residual
// velocity (e = 0, ė = ±v, u = ∓2v/T).
TEST(ImplicitTwisting, OnANoiseFreeDoubleIntegrator) {
  const double T = 0.01;
  struct Late {
    double u = 0.0, e = 0.0;
  };
  const auto run = [&](auto law) {
    double e = 1.0, v = 0.0;
    Late late;
    for (int k = 0; k < 2000; ++k) {
      const double u = law(e, v);
      e += T * v + T * T * u / 2.0;
      v += T * u;
      if (k >= 1000) late.u = std::max(late.u, std::abs(u)), late.e = std::max(late.e, std::abs(e));
    }
    return late;
  };
  const Late ex = run([&](double e, double v) { return explicit_twisting(e, v, kGains); });
  const Late zoh = run([&](double e, double v) { return implicit_twisting(e, v, kGains, T); });
  EXPECT_GE(ex.u, kGains.r1 - kGains.r2);
  EXPECT_GT(ex.e, 1e-5);
  EXPECT_EQ(zoh.e, 0.0);
  EXPECT_LT(zoh.u, ex.u);
}

}  // namespace
}  // namespace dorsa::engine
