// The corrected sigmoid of eq. 24–28 (ERRATA, "Sigmoid references") as the engine evaluates it:
// a move ζ0 → ζf follows ζ0 + (ζf − ζ0)·p(τ) with SegmentPhase's p, checked against ERRATA's
// printed test table and against eq. 24 with the corrected eq. 25–28 parameters written out
// literally — a formula the engine does not use.
#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "engine/trajectory/segment_phase.hpp"

namespace dorsa::engine {
namespace {

/// One move as the engine evaluates it.
struct Move {
  double zeta0, zetaf, d, k;

  [[nodiscard]] SegmentPhase phase() const { return SegmentPhase(d, k); }
  [[nodiscard]] double position(double tau) const {
    return zeta0 + (zetaf - zeta0) * phase().at(tau).p;
  }
  [[nodiscard]] double velocity(double tau) const {
    return (zetaf - zeta0) * phase().at(tau).dp_dt_per_s;
  }
  [[nodiscard]] double acceleration(double tau) const {
    return (zetaf - zeta0) * phase().at(tau).d2p_dt2_per_s2;
  }
  [[nodiscard]] double peak_speed() const {
    return std::abs(zetaf - zeta0) * phase().peak_rate_per_s();
  }
};

/// Eq. 24, s(τ) = a / (1 + b·e^(kτ)) + c, with the corrected parameters as ERRATA prints them:
/// b = e^(−k·d/2) (items 1–2), a = Δ(1 + b)(1 + bE) / (b(1 − E)) with E = e^(kd) (item 3),
/// c = ζ0 − a / (1 + b) (eq. 28).
struct PaperForm {
  double a, b, c, k;
  static PaperForm of(double zeta0, double zetaf, double d, double k) {
    const double delta = zetaf - zeta0;
    const double b = std::exp(-k * d / 2.0), e = std::exp(k * d);
    const double a = delta * (1.0 + b) * (1.0 + b * e) / (b * (1.0 - e));
    return {a, b, zeta0 - a / (1.0 + b), k};
  }
  [[nodiscard]] double position(double tau) const { return a / (1.0 + b * std::exp(k * tau)) + c; }
};

struct ErrataRow {
  // The test's name, spelled out: building it with std::string's operator+ inside gtest's name
  // generator trips a false positive of GCC 12's -Wrestrict in Release (-O3).
  const char* name;
  double k, a, b, c, velocity_at_0, peak_velocity, position_at_1_3, acceleration_at_1_3;
};

// ERRATA's test table: 0 → 45 deg over d = 6 s. Values printed to 10 decimals (b to 12, s'' to 6).
constexpr ErrataRow kErrataTable[] = {
    {"k1", 1.0, -49.7156126842, 0.049787068368, 47.3578063421, 2.2459853175, 12.4289031711,
     5.3215289500, 4.487214},
    {"k2", 2.0, -45.2236420491, 0.002478752177, 45.1118210246, 0.2230890666, 22.6118210246,
     1.3486975108, 5.288243},
};

class ErrataTable : public ::testing::TestWithParam<ErrataRow> {};

TEST_P(ErrataTable, TheEngineReproducesEveryColumnToItsPrintedPrecision) {
  const ErrataRow& row = GetParam();
  const Move move{0.0, 45.0, 6.0, row.k};
  EXPECT_NEAR(move.velocity(0.0), row.velocity_at_0, 5e-11);
  EXPECT_NEAR(move.velocity(3.0), row.peak_velocity, 5e-11);
  EXPECT_NEAR(move.peak_speed(), row.peak_velocity, 5e-11);
  EXPECT_NEAR(move.position(1.3), row.position_at_1_3, 5e-11);
  EXPECT_NEAR(move.acceleration(1.3), row.acceleration_at_1_3, 5e-7);
}

TEST_P(ErrataTable, ThePrintedParametersInEq24GiveTheEnginesCurve) {
  // a, b, c as printed, not recomputed: eq. 24 with them is the curve the engine follows.
  const ErrataRow& row = GetParam();
  const Move move{0.0, 45.0, 6.0, row.k};
  const PaperForm printed{row.a, row.b, row.c, row.k};
  // To the table's precision: b's last printed digit (5e-13) moves s by up to
  // |a|·e^(kτ)/(1 + b·e^(kτ))²·5e-13, about 2e-9 deg for k = 2.
  for (double tau = 0.0; tau <= 6.0; tau += 0.1)
    EXPECT_NEAR(printed.position(tau), move.position(tau), 5e-9) << tau;
  // And the literal corrected formulas give the printed values.
  const PaperForm literal = PaperForm::of(0.0, 45.0, 6.0, row.k);
  EXPECT_NEAR(literal.a, row.a, 5e-11);
  EXPECT_NEAR(literal.b, row.b, 5e-13);
  EXPECT_NEAR(literal.c, row.c, 5e-11);
}

INSTANTIATE_TEST_SUITE_P(K1AndK2, ErrataTable, ::testing::ValuesIn(kErrataTable),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(ErrataSigmoid, ARotationWherePrintedEq25FailedFollowsTheCorrectedForm) {
  // −20 → 20 deg: the printed eq. 25 gave no real b here (ERRATA items 1–2).
  const Move move{-20.0, 20.0, 6.0, 1.0};
  const PaperForm paper = PaperForm::of(-20.0, 20.0, 6.0, 1.0);
  EXPECT_GT(paper.b, 0.0);
  for (double tau = 0.0; tau <= 6.0; tau += 0.25)
    EXPECT_NEAR(paper.position(tau), move.position(tau), 1e-12) << tau;
}

TEST(ErrataSigmoid, EndVelocityRatioIsSech2OfKdOver4) {
  // ERRATA item 6: 18 % for k = 1, d = 6 s.
  const Move move{0.0, 45.0, 6.0, 1.0};
  const double ratio = move.velocity(6.0) / move.peak_speed();
  EXPECT_NEAR(ratio, 1.0 / std::pow(std::cosh(1.5), 2), 1e-14);
  EXPECT_NEAR(ratio, 0.18, 0.005);
}

TEST(ErrataSigmoid, AFallingMoveHasPositiveAAndNegativeVelocity) {
  const Move move{45.0, 0.0, 6.0, 2.0};
  EXPECT_GT(PaperForm::of(45.0, 0.0, 6.0, 2.0).a, 0.0);  // ERRATA item 4: a's sign
  EXPECT_LT(move.velocity(3.0), 0.0);
  EXPECT_DOUBLE_EQ(move.peak_speed(), (Move{0.0, 45.0, 6.0, 2.0}.peak_speed()));
}

TEST(ErrataSigmoid, StaysFiniteWhereThePaperFormWouldOverflow) {
  // k·d = 2000: e^(kd) overflows; the tanh form does not.
  const Move move{0.0, 10.0, 100.0, 20.0};
  EXPECT_FALSE(std::isfinite(std::exp(20.0 * 100.0)));
  EXPECT_DOUBLE_EQ(move.position(0.0), 0.0);
  EXPECT_DOUBLE_EQ(move.position(100.0), 10.0);
  EXPECT_EQ(move.velocity(0.0), 0.0);
  EXPECT_TRUE(std::isfinite(move.acceleration(50.01)));
}

TEST(ErrataSigmoid, TheProjectsSteepnessIsTheDefault) {
  const SegmentPhase project(8.0), explicit_k(8.0, 4.0 * std::acosh(10.0) / 8.0);
  for (double tau = 0.0; tau <= 8.0; tau += 0.5) {
    EXPECT_NEAR(project.at(tau).p, explicit_k.at(tau).p, 1e-15) << tau;
    EXPECT_NEAR(project.at(tau).dp_dt_per_s, explicit_k.at(tau).dp_dt_per_s, 1e-15) << tau;
  }
}

// Random moves: ζ0, ζf in ±60 deg, d from the language's shortest 0.01 s to 600 s, k·d in
// [2, 40].
rc::Gen<Move> moves() {
  return rc::gen::map(rc::gen::tuple(rc::gen::inRange(-600, 601), rc::gen::inRange(-600, 601),
                                     rc::gen::inRange(1, 60001), rc::gen::inRange(20, 401)),
                      [](const auto& t) {
                        const auto [z0, zf, d, kd] = t;
                        const double duration = d / 100.0;
                        return Move{z0 / 10.0, zf / 10.0, duration, (kd / 10.0) / duration};
                      });
}

RC_GTEST_PROP(ErrataSigmoidProperty, HitsEndpointsAndMidpoint, ()) {
  const Move m = *moves();
  const double tolerance = 1e-12 * (1.0 + std::abs(m.zeta0) + std::abs(m.zetaf));
  RC_ASSERT(std::abs(m.position(0.0) - m.zeta0) <= tolerance);
  RC_ASSERT(std::abs(m.position(m.d) - m.zetaf) <= tolerance);
  RC_ASSERT(std::abs(m.position(m.d / 2.0) - 0.5 * (m.zeta0 + m.zetaf)) <= tolerance);
}

RC_GTEST_PROP(ErrataSigmoidProperty, IsTheCorrectedEq24, ()) {
  const Move m = *moves();
  const PaperForm paper = PaperForm::of(m.zeta0, m.zetaf, m.d, m.k);
  // e^(kd) ≤ e^40 loses up to ~1e-10 of |Δ| to cancellation in the paper's form.
  const double tolerance = 1e-9 * (1.0 + std::abs(m.zetaf - m.zeta0));
  for (int i = 0; i <= 20; ++i) {
    const double tau = m.d * i / 20.0;
    RC_ASSERT(std::abs(paper.position(tau) - m.position(tau)) <= tolerance);
  }
}

RC_GTEST_PROP(ErrataSigmoidProperty, IsMonotoneAndPeaksAtMidSegment, ()) {
  const Move m = *moves();
  const double direction = m.zetaf >= m.zeta0 ? 1.0 : -1.0;
  double previous = m.position(0.0);
  for (int i = 1; i <= 400; ++i) {
    const double tau = m.d * i / 400.0;
    const double position = m.position(tau);
    RC_ASSERT(direction * (position - previous) >= -1e-12);
    RC_ASSERT(std::abs(m.velocity(tau)) <= m.peak_speed() * (1.0 + 1e-12));
    previous = position;
  }
  RC_ASSERT(std::abs(std::abs(m.velocity(m.d / 2.0)) - m.peak_speed()) <= 1e-12 * m.peak_speed());
}

RC_GTEST_PROP(ErrataSigmoidProperty, DerivativesMatchFiniteDifferences, ()) {
  const Move m = *moves();
  const double tau = m.d * *rc::gen::inRange(1, 1000) / 1000.0;
  const double h = m.d * 1e-4;
  const double fd_velocity = (m.position(tau + h) - m.position(tau - h)) / (2.0 * h);
  const double fd_acceleration = (m.velocity(tau + h) - m.velocity(tau - h)) / (2.0 * h);
  // Central differences err by about (h·k)²/6 relative (≤ 3e-6 at k·d = 40), plus rounding,
  // which at d = 0.01 s (h = 1 µs) is ~1e-16·|Δ|/h.
  const double scale_v = m.peak_speed();
  const double scale_a = m.peak_speed() * m.k;
  RC_ASSERT(std::abs(fd_velocity - m.velocity(tau)) <= 1e-5 * scale_v + 1e-8);
  RC_ASSERT(std::abs(fd_acceleration - m.acceleration(tau)) <= 1e-5 * scale_a + 1e-8);
}

}  // namespace
}  // namespace dorsa::engine
