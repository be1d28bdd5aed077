// The corrected sigmoid of eq. 24–28 (ERRATA, "Sigmoid references").
#include "engine/trajectory/sigmoid_segment.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

namespace dorsa::engine {
namespace {

struct ErrataRow {
  // The test's name, spelled out: building it with std::string's operator+ inside gtest's name
  // generator trips a false positive of GCC 12's -Wrestrict in Release (-O3).
  const char* name;
  double k, a, b, c, velocity_at_0, peak_velocity, position_at_1_3, acceleration_at_1_3;
};

// ERRATA's test table: 0 → 45 deg over d = 6 s. Values printed to 10 decimals (b to 12, s'' to 6).
constexpr ErrataRow kErrataTable[] = {
    {"k1", 1.0, -49.7156126842, 0.049787068368, 47.3578063421, 2.2459853175, 12.4289031711, 5.3215289500,
     4.487214},
    {"k2", 2.0, -45.2236420491, 0.002478752177, 45.1118210246, 0.2230890666, 22.6118210246, 1.3486975108,
     5.288243},
};

class ErrataTable : public ::testing::TestWithParam<ErrataRow> {};

TEST_P(ErrataTable, ReproducesEveryColumnToItsPrintedPrecision) {
  const ErrataRow& row = GetParam();
  const SigmoidSegment s(0.0, 45.0, 6.0, row.k);
  const SigmoidParameters p = s.paper_parameters();
  EXPECT_NEAR(p.a, row.a, 5e-11);
  EXPECT_NEAR(p.b, row.b, 5e-13);
  EXPECT_NEAR(p.c, row.c, 5e-11);
  EXPECT_NEAR(s.velocity(0.0), row.velocity_at_0, 5e-11);
  EXPECT_NEAR(s.velocity(3.0), row.peak_velocity, 5e-11);
  EXPECT_NEAR(s.peak_speed(), row.peak_velocity, 5e-11);
  EXPECT_NEAR(s.position(1.3), row.position_at_1_3, 5e-11);
  EXPECT_NEAR(s.acceleration(1.3), row.acceleration_at_1_3, 5e-7);
}

INSTANTIATE_TEST_SUITE_P(K1AndK2, ErrataTable, ::testing::ValuesIn(kErrataTable),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(SigmoidSegment, PaperFormWithCorrectedParametersEqualsTheTanhForm) {
  // Eq. 24 with the corrected eq. 27/28 parameters is the same function as the ERRATA form.
  const SigmoidSegment s(-20.0, 20.0, 6.0, 1.0);  // the rotation that broke the printed eq. 25
  const SigmoidParameters p = s.paper_parameters();
  EXPECT_GT(p.b, 0.0);
  for (double tau = 0.0; tau <= 6.0; tau += 0.25)
    EXPECT_NEAR(p.a / (1.0 + p.b * std::exp(tau)) + p.c, s.position(tau), 1e-12) << tau;
}

TEST(SigmoidSegment, CorrectedEq27MatchesItsLiteralForm) {
  // a = Δ(1 + b)(1 + bE) / (b(1 − E)), E = e^(kd), as ERRATA item 3 prints it.
  const double delta = 45.0, k = 1.0, d = 6.0;
  const double b = std::exp(-k * d / 2.0), e = std::exp(k * d);
  const double literal_a = delta * (1.0 + b) * (1.0 + b * e) / (b * (1.0 - e));
  EXPECT_NEAR(SigmoidSegment(0.0, delta, d, k).paper_parameters().a, literal_a, 1e-11);
}

TEST(SigmoidSegment, EndVelocityRatioIsSech2OfKdOver4) {
  // ERRATA item 6: 18 % for k = 1, d = 6 s.
  const SigmoidSegment s(0.0, 45.0, 6.0, 1.0);
  const double ratio = s.velocity(6.0) / s.peak_speed();
  EXPECT_NEAR(ratio, 1.0 / std::pow(std::cosh(1.5), 2), 1e-14);
  EXPECT_NEAR(ratio, 0.18, 0.005);
}

TEST(SigmoidSegment, AFallingMoveHasPositiveAAndNegativeVelocity) {
  const SigmoidSegment s(45.0, 0.0, 6.0, 2.0);
  EXPECT_GT(s.paper_parameters().a, 0.0);
  EXPECT_LT(s.velocity(3.0), 0.0);
  EXPECT_DOUBLE_EQ(s.peak_speed(), SigmoidSegment(0.0, 45.0, 6.0, 2.0).peak_speed());
}

TEST(SigmoidSegment, StaysFiniteWhereThePaperFormWouldOverflow) {
  // k·d = 2000: e^(kd) overflows; the tanh form and the reduced eq. 27 do not.
  const SigmoidSegment s(0.0, 10.0, 100.0, 20.0);
  EXPECT_TRUE(std::isfinite(s.paper_parameters().a));
  EXPECT_DOUBLE_EQ(s.position(0.0), 0.0);
  EXPECT_DOUBLE_EQ(s.position(100.0), 10.0);
  EXPECT_EQ(s.velocity(0.0), 0.0);
  EXPECT_TRUE(std::isfinite(s.acceleration(50.01)));
}

// Random moves: ζ0, ζf in ±60 deg, d in [0.5, 600] s, k·d in [2, 40].
struct Move {
  double zeta0, zetaf, d, k;
};

rc::Gen<Move> moves() {
  return rc::gen::map(rc::gen::tuple(rc::gen::inRange(-600, 601), rc::gen::inRange(-600, 601),
                                     rc::gen::inRange(5, 6001), rc::gen::inRange(20, 401)),
                      [](const auto& t) {
                        const auto [z0, zf, d, kd] = t;
                        const double duration = d / 10.0;
                        return Move{z0 / 10.0, zf / 10.0, duration, (kd / 10.0) / duration};
                      });
}

RC_GTEST_PROP(SigmoidSegmentProperty, HitsEndpointsAndMidpoint, ()) {
  const Move m = *moves();
  const SigmoidSegment s(m.zeta0, m.zetaf, m.d, m.k);
  const double tolerance = 1e-12 * (1.0 + std::abs(m.zeta0) + std::abs(m.zetaf));
  RC_ASSERT(std::abs(s.position(0.0) - m.zeta0) <= tolerance);
  RC_ASSERT(std::abs(s.position(m.d) - m.zetaf) <= tolerance);
  RC_ASSERT(std::abs(s.position(m.d / 2.0) - 0.5 * (m.zeta0 + m.zetaf)) <= tolerance);
}

RC_GTEST_PROP(SigmoidSegmentProperty, IsMonotoneAndPeaksAtMidSegment, ()) {
  const Move m = *moves();
  const SigmoidSegment s(m.zeta0, m.zetaf, m.d, m.k);
  const double direction = m.zetaf >= m.zeta0 ? 1.0 : -1.0;
  double previous = s.position(0.0);
  for (int i = 1; i <= 400; ++i) {
    const double tau = m.d * i / 400.0;
    const double position = s.position(tau);
    RC_ASSERT(direction * (position - previous) >= -1e-12);
    RC_ASSERT(std::abs(s.velocity(tau)) <= s.peak_speed() * (1.0 + 1e-12));
    previous = position;
  }
  RC_ASSERT(std::abs(std::abs(s.velocity(m.d / 2.0)) - s.peak_speed()) <= 1e-12 * s.peak_speed());
}

RC_GTEST_PROP(SigmoidSegmentProperty, DerivativesMatchFiniteDifferences, ()) {
  const Move m = *moves();
  const SigmoidSegment s(m.zeta0, m.zetaf, m.d, m.k);
  const double tau = m.d * *rc::gen::inRange(1, 1000) / 1000.0;
  const double h = m.d * 1e-4;
  const double fd_velocity = (s.position(tau + h) - s.position(tau - h)) / (2.0 * h);
  const double fd_acceleration = (s.velocity(tau + h) - s.velocity(tau - h)) / (2.0 * h);
  // Central differences err by about (h·k)²/6 relative (≤ 3e-6 at k·d = 40), plus rounding.
  const double scale_v = s.peak_speed();
  const double scale_a = s.peak_speed() * m.k;
  RC_ASSERT(std::abs(fd_velocity - s.velocity(tau)) <= 1e-5 * scale_v + 1e-8);
  RC_ASSERT(std::abs(fd_acceleration - s.acceleration(tau)) <= 1e-5 * scale_a + 1e-8);
}

}  // namespace
}  // namespace dorsa::engine
