// Report figures against telemetry with known answers, written by the real recorder.
#include "sessions/metrics.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "sessions/session_reader.hpp"
#include "tests/sessions/synthetic_session.hpp"

namespace dorsa::sessions {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

constexpr double kT = 0.01;
constexpr double kTol = 1e-4;  // float32 storage of angles of tens of degrees

using Fill = std::function<void(Record&, const StandardColumnIds&, double t)>;

Metrics metrics_of(std::size_t ticks, const Fill& fill, MetricsOptions options = {},
                   ColumnOptions columns = {true}) {
  TempDir tmp;
  const fs::path folder = testing::write_session(
      tmp.path(), ticks,
      [&](Record& r, const StandardColumnIds& ids, std::size_t k) {
        const double t = kT * static_cast<double>(k);
        testing::fill_at_rest(r, ids, t);
        fill(r, ids, t);
      },
      columns);
  Session session;
  const Status s = Session::open(folder, session);
  EXPECT_TRUE(s.ok()) << s.error;
  return compute_metrics(session.telemetry(), options);
}

/// The reference moves (a slow sine per joint) so that errors are not measured against zeros.
double reference(std::size_t j, double t) {
  return 10.0 * std::sin(0.3 * t + static_cast<double>(j));
}
double reference_vel(std::size_t j, double t) {
  return 3.0 * std::cos(0.3 * t + static_cast<double>(j));
}

void set_tracking(Record& r, const StandardColumnIds& ids, double t, std::size_t j, double delta_a,
                  double delta_b) {
  r.set(*ids.ref_deg[j], reference(j, t));
  r.set(*ids.meas_deg[j], reference(j, t) + delta_a);
  r.set(*ids.ref_vel_deg_s[j], reference_vel(j, t));
  r.set(*ids.vel_est_deg_s[j], reference_vel(j, t) + delta_b);
}

TEST(Metrics, ConstantErrorsGiveExactRmsMaxAndEq31) {
  // δ_a,j = 0.01 (j+1) deg, δ_b,j = 0.1 (j+1) deg/s on every record; 12 s, settled after 5 s.
  const Metrics m = metrics_of(1200, [](Record& r, const StandardColumnIds& ids, double t) {
    for (std::size_t j = 0; j < kJointCount; ++j)
      set_tracking(r, ids, t, j, 0.01 * static_cast<double>(j + 1),
                   0.1 * static_cast<double>(j + 1));
  });
  // The figures in closed form, not summed again here: Σ_{j=1..23} j² = 23·24·47/6 = 4324, so
  // Σ δ_a² = 0.4324 deg², Σ δ_b² = 43.24 (deg/s)², eq. 31 = 43.6724 on every settled record.
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const double a = 0.01 * static_cast<double>(j + 1), b = 0.1 * static_cast<double>(j + 1);
    ASSERT_EQ(m.joints[j].name, kJointNames[j]);
    EXPECT_NEAR(*m.joints[j].rms_error_deg, a, kTol);
    EXPECT_NEAR(*m.joints[j].max_abs_error_deg, a, kTol);
    EXPECT_NEAR(*m.joints[j].rms_velocity_error_deg_s, b, kTol);
  }
  EXPECT_EQ(m.samples, 1200u);
  EXPECT_EQ(m.settled_samples, 700u);
  EXPECT_NEAR(m.duration_s, 12.0, 1e-9);
  EXPECT_NEAR(*m.rms_error_deg, 0.137113092008021, kTol);  // √(0.4324/23)
  EXPECT_NEAR(*m.max_abs_error_deg, 0.23, kTol);
  EXPECT_EQ(*m.max_abs_error_joint, "alpha5");
  EXPECT_NEAR(*m.rms_velocity_error_deg_s, 1.371130920080209, kTol);  // √(43.24/23)
  EXPECT_NEAR(*m.mse_eq31_max_settled, 43.6724, 1e-3);
  EXPECT_NEAR(*m.mse_eq31_final, 43.6724, 1e-3);
  EXPECT_NEAR(*m.error_norm_max_settled_deg, 0.657571288910944, kTol);  // √0.4324
  EXPECT_NEAR(*m.band_share_settled, 1.0, 1e-12);
  // Always inside 0.25°: the band is reached at the first record.
  ASSERT_TRUE(m.convergence_time_s);
  EXPECT_DOUBLE_EQ(*m.convergence_time_s, 0.0);
}

TEST(Metrics, SettlingWindowStartsAtSettleAndSkipsPausedAndStopped) {
  const Fill fill = [](Record& r, const StandardColumnIds& ids, double t) {
    // 5° before 5 s; 0.1° after; 9° while paused (8–9 s) and stopped (11 s on).
    const bool paused = t >= 8.0 && t < 9.0, stopped = t >= 11.0;
    const double e = t < 5.0 ? 5.0 : paused || stopped ? 9.0 : 0.1;
    for (std::size_t j = 0; j < kJointCount; ++j)
      set_tracking(r, ids, t, j, e, 0.0);
    r.set(*ids.mode, paused ? 1 : stopped ? 3 : 0);
  };
  const Metrics settled = metrics_of(1200, fill);
  EXPECT_EQ(settled.settled_samples, 500u);  // 5–11 s less the paused second
  EXPECT_NEAR(*settled.rms_error_deg, 0.1, kTol);
  EXPECT_NEAR(*settled.max_abs_error_deg, 0.1, kTol);
  EXPECT_NEAR(*settled.mse_eq31_max_settled, 23 * 0.01, 1e-3);
  EXPECT_NEAR(*settled.mse_eq31_max, 23 * 81.0, 1e-1);

  MetricsOptions from_start;
  from_start.settle_s = 0.0;
  const Metrics all = metrics_of(1200, fill, from_start);
  EXPECT_EQ(all.settled_samples, 1000u);
  EXPECT_NEAR(*all.max_abs_error_deg, 5.0, kTol);
  EXPECT_NEAR(*all.rms_error_deg, std::sqrt((500 * 25.0 + 500 * 0.01) / 1000), kTol);

  MetricsOptions late;
  late.settle_s = 100.0;
  const Metrics none = metrics_of(1200, fill, late);
  EXPECT_EQ(none.settled_samples, 0u);
  EXPECT_FALSE(none.rms_error_deg);
  EXPECT_FALSE(none.mse_eq31_max_settled);
}

TEST(Metrics, SineErrorHasRmsOfPeakOverRootTwo) {
  const double amplitude = 0.3;
  const Metrics m = metrics_of(1500, [&](Record& r, const StandardColumnIds& ids, double t) {
    for (std::size_t j = 0; j < kJointCount; ++j)
      set_tracking(r, ids, t, j, j == 20 ? amplitude * std::sin(2 * std::numbers::pi * t) : 0.0,
                   0.0);
  });
  // 5–15 s is ten whole periods of 100 samples: the sampled RMS is exact.
  EXPECT_NEAR(*m.joints[20].rms_error_deg, amplitude / std::sqrt(2.0), kTol);
  EXPECT_NEAR(*m.joints[20].max_abs_error_deg, amplitude, kTol);
  EXPECT_NEAR(*m.rms_error_deg, amplitude / std::sqrt(2.0 * kJointCount), kTol);
  EXPECT_NEAR(*m.joints[0].max_abs_error_deg, 0.0, kTol);
}

TEST(Metrics, TimeToTheBandNeedsOneSecondInside) {
  // Out of the band, a 0.5 s dip inside at 2 s that does not count, then in from 3.2 s on.
  const Fill step = [](Record& r, const StandardColumnIds& ids, double t) {
    const double e = (t >= 2.0 && t < 2.5) || t >= 3.2 - 1e-9 ? 0.1 : 1.0;
    for (std::size_t j = 0; j < kJointCount; ++j)
      set_tracking(r, ids, t, j, j == 3 ? -e : 0.02, 0.0);
  };
  const Metrics m = metrics_of(800, step);
  ASSERT_TRUE(m.convergence_time_s);
  EXPECT_NEAR(*m.convergence_time_s, 3.2, 1e-9);
  EXPECT_NEAR(*m.band_share_settled, 1.0, 1e-12);  // settled from 5 s: always inside
  MetricsOptions early;
  early.settle_s = 1.0;  // 1–2 s out, 2–2.5 s in, 2.5–3.2 s out, 3.2–8 s in: 530 of 700 records
  EXPECT_NEAR(*metrics_of(800, step, early).band_share_settled, 530.0 / 700.0, 1e-12);

  MetricsOptions strict;
  strict.band_deg = 0.05;
  EXPECT_FALSE(metrics_of(800, step, strict).convergence_time_s);  // never

  // In the band only for the last 0.99 s: not long enough.
  const Metrics late = metrics_of(500, [](Record& r, const StandardColumnIds& ids, double t) {
    for (std::size_t j = 0; j < kJointCount; ++j)
      set_tracking(r, ids, t, j, t >= 4.01 - 1e-9 ? 0 : 1, 0);
  });
  EXPECT_FALSE(late.convergence_time_s);
}

TEST(Metrics, ChatteringInHoldsIsPeakToPeakAfterTheFirstSecond) {
  // Segment 1 is a hold from 10 s to 20 s. Inside: alpha1 has δ_a = 0.2 + 0.05 sin(2π t),
  // theta11 a constant 0.1; a 2° transient in the hold's first second must not count.
  const Metrics m = metrics_of(2500, [](Record& r, const StandardColumnIds& ids, double t) {
    const bool hold = t >= 10.0 - 1e-9 && t < 20.0 - 1e-9;
    r.set(*ids.segment, t < 10.0 - 1e-9 ? 0 : hold ? 1 : 2);
    r.set(*ids.hold, hold ? 1 : 0);
    const double transient = hold && t < 10.8 ? 2.0 : 0.0;
    for (std::size_t j = 0; j < kJointCount; ++j)
      set_tracking(r, ids, t, j, 0.0, 0.0);
    set_tracking(r, ids, t, column_joint_index(1),
                 0.2 + 0.05 * std::sin(2 * std::numbers::pi * t) + transient, 0.0);
    set_tracking(r, ids, t, 0, 0.1, 0.0);
  });
  ASSERT_EQ(m.holds.size(), 1u);
  const HoldMetrics& h = m.holds[0];
  EXPECT_EQ(h.segment, 1);
  EXPECT_NEAR(h.start_s, 10.0, 1e-9);
  EXPECT_NEAR(h.end_s, 19.99, 1e-9);
  EXPECT_EQ(h.samples, 900u);
  EXPECT_EQ(h.worst_joint, "alpha1");
  EXPECT_NEAR(h.max_peak_to_peak_deg, 0.1, kTol);
  const double norm_pp = std::sqrt(0.25 * 0.25 + 0.01) - std::sqrt(0.15 * 0.15 + 0.01);
  EXPECT_NEAR(h.norm_peak_to_peak_deg, norm_pp, kTol);
  EXPECT_NEAR(h.norm_amplitude_deg, norm_pp / 2, kTol);
  EXPECT_NEAR(*m.hold_peak_to_peak_max_deg, 0.1, kTol);
  EXPECT_NEAR(*m.hold_norm_amplitude_max_deg, norm_pp / 2, kTol);
  EXPECT_NEAR(*m.joints[column_joint_index(1)].hold_peak_to_peak_deg, 0.1, kTol);
  EXPECT_NEAR(*m.joints[0].hold_peak_to_peak_deg, 0.0, kTol);
}

TEST(Metrics, ChatteringOnTheTruthIsFreeOfTheMeasurementsSteps) {
  // Hold 10–20 s. alpha1's measured angle jumps between two ADC steps (0.084° apart) while the
  // true angle dithers by ±0.01° around the reference; theta12's true error drifts 0.001°/s.
  // The truth's figures must come from true_ − ref_ alone, over the same window.
  const double step = 0.084;
  const Metrics m = metrics_of(2500, [&](Record& r, const StandardColumnIds& ids, double t) {
    const bool hold = t >= 10.0 - 1e-9 && t < 20.0 - 1e-9;
    r.set(*ids.segment, t < 10.0 - 1e-9 ? 0 : hold ? 1 : 2);
    r.set(*ids.hold, hold ? 1 : 0);
    const std::size_t k = static_cast<std::size_t>(std::lround(t / kT));
    for (std::size_t j = 0; j < kJointCount; ++j) {
      set_tracking(r, ids, t, j, 0.0, 0.0);
      r.set(*ids.true_deg[j], reference(j, t));
    }
    const std::size_t a1 = column_joint_index(1);
    set_tracking(r, ids, t, a1, k % 2 == 0 ? 0.0 : step, 0.0);
    // A 3° transient in the hold's first second must not count on the truth either.
    const double transient = hold && t < 10.5 ? 3.0 : 0.0;
    r.set(*ids.true_deg[a1],
          reference(a1, t) + 0.01 * std::sin(2 * std::numbers::pi * t) + transient);
    r.set(*ids.true_deg[1], reference(1, t) + 0.001 * t);
  });
  ASSERT_EQ(m.holds.size(), 1u);
  const HoldMetrics& h = m.holds[0];
  EXPECT_NEAR(h.max_peak_to_peak_deg, step, kTol);
  EXPECT_EQ(h.worst_joint, "alpha1");
  ASSERT_TRUE(h.true_max_peak_to_peak_deg);
  EXPECT_NEAR(*h.true_max_peak_to_peak_deg, 0.02, kTol);
  EXPECT_EQ(h.true_worst_joint, "alpha1");
  // theta12's drift over the window 11–19.99 s.
  EXPECT_NEAR(*h.joint_true_peak_to_peak_deg[1], 0.001 * 8.99, kTol);
  // The true norm: √(a² + d²) with a = 0.01 sin(2πt), d = 0.001 t over 11–19.99 s, sampled.
  double norm_min = 1e9, norm_max = 0.0;
  for (int k = 1100; k < 2000; ++k) {
    const double t = kT * k;
    const double norm = std::hypot(0.01 * std::sin(2 * std::numbers::pi * t), 0.001 * t);
    norm_min = std::min(norm_min, norm);
    norm_max = std::max(norm_max, norm);
  }
  EXPECT_NEAR(*h.true_norm_peak_to_peak_deg, norm_max - norm_min, kTol);
  EXPECT_NEAR(*h.true_norm_amplitude_deg, (norm_max - norm_min) / 2, kTol);
  EXPECT_NEAR(*m.hold_true_peak_to_peak_max_deg, 0.02, kTol);
  EXPECT_NEAR(*m.hold_true_norm_amplitude_max_deg, (norm_max - norm_min) / 2, kTol);
  EXPECT_NEAR(*m.joints[column_joint_index(1)].hold_true_peak_to_peak_deg, 0.02, kTol);
  EXPECT_NEAR(*m.hold_peak_to_peak_max_deg, step, kTol);  // the measured figure is unchanged

  const nlohmann::json j = metrics_json(m);
  EXPECT_NEAR(j["hold_true_peak_to_peak_max_deg"].get<double>(), 0.02, kTol);
  EXPECT_NEAR(j["hold_true_norm_amplitude_max_deg"].get<double>(), (norm_max - norm_min) / 2, kTol);
  EXPECT_EQ(j["holds"][0]["true_worst_joint"], "alpha1");
  EXPECT_NEAR(j["joints"][column_joint_index(1)]["hold_true_peak_to_peak_deg"].get<double>(), 0.02,
              kTol);
}

TEST(Metrics, ChatteringOnTheTruthIsNullWithoutTruthColumns) {
  const Metrics m = metrics_of(
      2000,
      [](Record& r, const StandardColumnIds& ids, double t) {
        r.set(*ids.hold, t >= 10.0 - 1e-9 ? 1 : 0);
        r.set(*ids.segment, t >= 10.0 - 1e-9 ? 1 : 0);
        for (std::size_t j = 0; j < kJointCount; ++j)
          set_tracking(r, ids, t, j, 0.05 * std::sin(t), 0.0);
      },
      {}, ColumnOptions{false});
  ASSERT_EQ(m.holds.size(), 1u);
  EXPECT_GT(m.holds[0].max_peak_to_peak_deg, 0.0);
  EXPECT_FALSE(m.holds[0].true_max_peak_to_peak_deg);
  EXPECT_FALSE(m.hold_true_peak_to_peak_max_deg);
  EXPECT_FALSE(m.joints[0].hold_true_peak_to_peak_deg);
  const nlohmann::json j = metrics_json(m);
  EXPECT_TRUE(j["hold_true_peak_to_peak_max_deg"].is_null());
  EXPECT_TRUE(j["hold_true_norm_amplitude_max_deg"].is_null());
  EXPECT_TRUE(j["holds"][0]["true_worst_joint"].is_null());
}

TEST(Metrics, PausesAreStretchesOfPausedRecords) {
  // Paused 3–4.5 s and 7–7.25 s; stopping from 9 s on counts as no pause.
  const Metrics m = metrics_of(1000, [](Record& r, const StandardColumnIds& ids, double t) {
    const bool paused = (t >= 3.0 - 1e-9 && t < 4.5 - 1e-9) || (t >= 7.0 - 1e-9 && t < 7.25 - 1e-9);
    r.set(*ids.mode, paused ? 1 : t >= 9.0 - 1e-9 ? 2 : 0);
  });
  ASSERT_TRUE(m.pauses);
  EXPECT_EQ(*m.pauses, 2u);
  EXPECT_NEAR(*m.paused_s, 1.75, 1e-9);
  EXPECT_EQ(metrics_json(m)["pauses"], 2);

  const Metrics none = metrics_of(300, [](Record&, const StandardColumnIds&, double) {});
  EXPECT_EQ(*none.pauses, 0u);
  EXPECT_NEAR(*none.paused_s, 0.0, 1e-12);
}

TEST(Metrics, TheInteractionForceTaresAllThreeChannelsOfAThreeAxisCell) {
  const Metrics m = metrics_of(
      500,
      [](Record& r, const StandardColumnIds& ids, double t) {
        const bool later = t > 1.0;
        r.set(*ids.pad_N[2], later ? 8.0 + 3.0 : 8.0);          // 8 N preload, then 3 N more
        r.set(*ids.pad_shear_x_N[2], later ? 2.0 - 4.0 : 2.0);  // 2 N of weight at attach
        r.set(*ids.pad_shear_y_N[2], 0.0);
      },
      {}, ColumnOptions{.simulation_truth = true, .shear_cells = true});
  EXPECT_NEAR(*m.max_interaction_force_N[2], 5.0, kTol);  // ‖(3, −4, 0)‖
  EXPECT_NEAR(*m.max_pad_force_N[2], 11.0, kTol);         // the raw normal, preload and all
  EXPECT_NEAR(metrics_json(m)["max_interaction_force_N"][2].get<double>(), 5.0, kTol);
}

TEST(Metrics, PadForcesVelocityEstimateAndTrunk) {
  const Metrics m = metrics_of(1000, [](Record& r, const StandardColumnIds& ids, double t) {
    const bool peak = std::abs(t - 7.0) < 1e-9;
    for (std::size_t p = 0; p < kPadCount; ++p) {
      const double f = 10.0 * static_cast<double>(p + 1);
      r.set(*ids.pad_N[p], peak ? f + 7.0 : f);
      r.set(*ids.true_pad_N[p], f + 1.0);
    }
    if (std::abs(t - 2.0) < 1e-9) r.set(*ids.pad_N[5], -80.0);  // a pull counts by its size
    for (std::size_t j = 0; j < kJointCount; ++j) {
      r.set(*ids.true_vel_deg_s[j], reference_vel(j, t));
      // The estimate: 3 deg/s off before settling, 0.5 deg/s after.
      r.set(*ids.vel_est_deg_s[j], reference_vel(j, t) + (t < 5.0 ? 3.0 : 0.5));
    }
    r.set(*ids.plan_deg[0], 20.0 * std::sin(t));
    r.set(*ids.trunk_deg[0], 20.0 * std::sin(t) - 1.5);  // pads compress: the trunk lags
    r.set(*ids.plan_deg[2], 5.0);
    r.set(*ids.trunk_deg[2], 5.0 + (std::abs(t - 6.0) < 1e-9 ? 0.8 : 0.2));
  });
  for (std::size_t p = 0; p < kPadCount; ++p) {
    EXPECT_NEAR(*m.max_pad_force_N[p], p == 5 ? 80.0 : 10.0 * (p + 1) + 7.0, kTol);
    EXPECT_NEAR(*m.max_true_pad_force_N[p], 10.0 * (p + 1) + 1.0, kTol);
    // Against the first record (the attach frame, the tare): 7 N at the peak, 140 N for the pull.
    EXPECT_NEAR(*m.max_interaction_force_N[p], p == 5 ? 140.0 : 7.0, kTol);
  }
  EXPECT_NEAR(*m.velocity_estimate_rms_deg_s, 0.5, kTol);
  EXPECT_NEAR(*m.velocity_estimate_max_deg_s, 0.5, kTol);
  EXPECT_NEAR(*m.joints[7].velocity_estimate_max_deg_s, 0.5, kTol);
  ASSERT_EQ(m.trunk_vs_plan.size(), 3u);
  EXPECT_EQ(m.trunk_vs_plan[0].axis, "flexion");
  EXPECT_NEAR(*m.trunk_vs_plan[0].max_abs_deg, 1.5, kTol);
  EXPECT_NEAR(*m.trunk_vs_plan[0].rms_deg, 1.5, kTol);
  EXPECT_NEAR(*m.trunk_vs_plan[1].max_abs_deg, 0.0, kTol);
  EXPECT_NEAR(*m.trunk_vs_plan[2].max_abs_deg, 0.8, kTol);
  EXPECT_NEAR(*m.trunk_vs_plan[2].rms_deg, std::sqrt((499 * 0.04 + 0.64) / 500), kTol);
}

TEST(Metrics, MissingColumnsDisableOnlyTheFiguresThatNeedThem) {
  const Metrics m = metrics_of(
      700,
      [](Record& r, const StandardColumnIds& ids, double t) {
        for (std::size_t j = 0; j < kJointCount; ++j)
          set_tracking(r, ids, t, j, 0.05, 0.0);
      },
      {}, ColumnOptions{false});
  EXPECT_FALSE(m.velocity_estimate_rms_deg_s);
  EXPECT_TRUE(m.trunk_vs_plan.empty());
  EXPECT_FALSE(m.max_true_pad_force_N[0]);
  EXPECT_NEAR(*m.max_abs_error_deg, 0.05, kTol);
  EXPECT_TRUE(m.mse_eq31_max_settled);
  const nlohmann::json j = metrics_json(m);
  EXPECT_TRUE(j["velocity_estimate_rms_deg_s"].is_null());
  EXPECT_TRUE(j["max_true_pad_force_N"].is_null());
}

TEST(Metrics, Eq31OfOneRecordIsTheSumOfSquares) {
  const Schema schema{standard_columns()};
  Record r{schema};
  const StandardColumnIds ids = StandardColumnIds::resolve(schema);
  testing::fill_at_rest(r, ids, 0.0);
  r.set(*ids.meas_deg[0], 0.5);       // δ_a = 0.5 deg
  r.set(*ids.vel_est_deg_s[1], 2.0);  // δ_b = 2 deg/s
  EXPECT_NEAR(*mse_eq31(ids, schema, r.bytes().data()), 0.25 + 4.0, 1e-12);
  r.set(*ids.meas_deg[3], std::nan(""));
  EXPECT_FALSE(mse_eq31(ids, schema, r.bytes().data()));
}

}  // namespace
}  // namespace dorsa::sessions

namespace dorsa::sessions {
namespace {

TEST(Metrics, TermSharesAreEachTermsPartOfTheSettledCommand) {
  // Before 5 s the integral carries everything (left out); settled, the five terms carry
  // 1 : 2 : 3 : 4 : 0 of the command, the sliding part alternating in sign like a relay.
  const Metrics m = metrics_of(1000, [](Record& r, const StandardColumnIds& ids, double t) {
    const bool settled = t >= 5.0;
    const double relay = (static_cast<long>(std::lround(t / kT)) % 2 == 0) ? 4.0 : -4.0;
    const std::array<double, 5> terms = settled ? std::array<double, 5>{1.0, 2.0, 3.0, relay, 0.0}
                                                : std::array<double, 5>{0.0, 0.0, 9.0, 0.0, 0.0};
    for (std::size_t k = 0; k < terms.size(); ++k)
      r.set(*ids.term_duty[k], terms[k]);
  });
  ASSERT_TRUE(m.term_shares.has_value());
  const std::array<double, 5> expected{0.1, 0.2, 0.3, 0.4, 0.0};
  for (std::size_t k = 0; k < expected.size(); ++k)
    EXPECT_NEAR((*m.term_shares)[k], expected[k], 1e-6) << kControlTerms[k].name;
}

TEST(Metrics, TrueErrorIsTruthAgainstReferenceNotTheMeasurement) {
  // The measurement lags 0.09 deg behind on every joint; the truth is 0.02 deg ahead, 0.05 on
  // theta12 in the settled window.
  const Metrics m = metrics_of(1000, [](Record& r, const StandardColumnIds& ids, double t) {
    for (std::size_t j = 0; j < kJointCount; ++j) {
      set_tracking(r, ids, t, j, -0.09, 0.0);
      const double ahead = kJointNames[j] == std::string_view("theta12") && t >= 5.0 ? 0.05 : 0.02;
      r.set(*ids.true_deg[j], reference(j, t) + ahead);
    }
  });
  EXPECT_NEAR(*m.max_abs_error_deg, 0.09, kTol);
  ASSERT_TRUE(m.true_max_abs_error_deg.has_value());
  EXPECT_NEAR(*m.true_max_abs_error_deg, 0.05, kTol);
  EXPECT_EQ(m.true_max_abs_error_joint, "theta12");
  const double rms = std::sqrt((22.0 * 0.02 * 0.02 + 0.05 * 0.05) / 23.0);
  EXPECT_NEAR(*m.true_rms_error_deg, rms, kTol);
}

}  // namespace
}  // namespace dorsa::sessions
