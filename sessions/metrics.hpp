// Figures of a session computed from its telemetry alone (docs/sessions.md, "Metrics"), in one
// streaming pass: memory stays flat however long the session.
//
// δ_a,j = meas_j − ref_j (deg) and δ_b,j = vel_est_j − ref_vel_j (deg/s), the paper's tracking
// error state (§2.3). The settled window holds the records with t_s ≥ settle_s in mode `run`.
// In simulation the hold chattering is also taken on the truth, true_j − ref_j: the measured
// figure cannot fall below the ADC's steps, the true one shows what the control law does.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dsl/plan/joints.hpp"
#include "dsl/plan/pads.hpp"
#include "dsl/plan/posture.hpp"
#include "sessions/columns.hpp"

namespace dorsa::sessions {

class TelemetryFile;

struct MetricsOptions {
  double settle_s = 5.0;      ///< settled window starts this long after therapy start (t_s = 0)
  double band_deg = 0.25;     ///< §3.2's "acceptable region" for the tracking error
  double band_dwell_s = 1.0;  ///< the error must stay in the band this long to count as reached
  double hold_skip_s = 1.0;   ///< first part of every hold left out of the chattering figures
};

struct JointMetrics {
  std::string name;
  std::optional<double> rms_error_deg, max_abs_error_deg;  ///< |δ_a|, settled window
  std::optional<double> rms_velocity_error_deg_s, max_abs_velocity_error_deg_s;    ///< |δ_b|
  std::optional<double> velocity_estimate_rms_deg_s, velocity_estimate_max_deg_s;  ///< vs truth
  std::optional<double> hold_peak_to_peak_deg;       ///< largest over the holds
  std::optional<double> hold_true_peak_to_peak_deg;  ///< the same on the truth (simulation)
};

/// Chattering in one hold segment, over its window (the hold after hold_skip_s, mode run).
struct HoldMetrics {
  std::int32_t segment = -1;
  double start_s = 0.0;               ///< first record of the hold
  double end_s = 0.0;                 ///< last record of the hold
  std::uint64_t samples = 0;          ///< records in the window
  double max_peak_to_peak_deg = 0.0;  ///< max over joints of (max δ_a,j − min δ_a,j)
  std::string worst_joint;
  double norm_peak_to_peak_deg = 0.0;  ///< max ‖δ_a‖ − min ‖δ_a‖
  double norm_amplitude_deg = 0.0;     ///< half of it: the amplitude of the norm's oscillation
  std::array<std::optional<double>, kJointCount> joint_peak_to_peak_deg;  ///< per tracked joint

  /// The same on the truth, true_j − ref_j, over the same records (simulation only; null
  /// without true_* columns or fewer than 2 finite records).
  std::optional<double> true_max_peak_to_peak_deg;
  std::string true_worst_joint;
  std::optional<double> true_norm_peak_to_peak_deg, true_norm_amplitude_deg;
  std::array<std::optional<double>, kJointCount> joint_true_peak_to_peak_deg;
};

/// The patient's real trunk against the planned posture (simulation), settled window.
struct AxisMetrics {
  std::string axis;  ///< "flexion", "side_flexion", "rotation"
  std::optional<double> rms_deg, max_abs_deg;
};

struct Metrics {
  MetricsOptions options;
  double control_period_s = 0.0;
  std::uint64_t samples = 0;          ///< records read
  std::uint64_t settled_samples = 0;  ///< records in the settled window
  std::optional<double> first_t_s, last_t_s;
  double duration_s = 0.0;  ///< span of the records plus one period (0 without records)

  /// Eq. 31: MSE(kT) = Σ_j δ_a,j² + δ_b,j² — an instantaneous squared norm in deg² + (deg/s)²,
  /// neither a mean nor averaged over time (ERRATA). Null without all 4 × 23 columns.
  std::optional<double> mse_eq31_max_settled, mse_eq31_max_settled_t_s, mse_eq31_max,
      mse_eq31_final;

  std::optional<double> rms_error_deg;      ///< over joints and settled records
  std::optional<double> max_abs_error_deg;  ///< over joints and settled records
  std::optional<std::string> max_abs_error_joint;
  std::optional<double> max_abs_error_t_s;
  std::optional<double> rms_velocity_error_deg_s, max_abs_velocity_error_deg_s;  ///< δ_b

  /// First t from which max_j |δ_a,j| ≤ band_deg holds on every record for band_dwell_s (that
  /// many records × period, in mode run); null: never.
  std::optional<double> convergence_time_s;
  /// Share of the settled records with max_j |δ_a,j| ≤ band_deg (0…1).
  std::optional<double> band_share_settled;
  /// Max over the settled window of ‖δ_a‖ = √Σ_j δ_a,j² (deg): eq. 31's position part as a norm
  /// in degrees, the quantity of Fig. 13 and of the paper's "never beyond 0.4 degrees".
  std::optional<double> error_norm_max_settled_deg;

  /// vel_est − true_vel over joints and settled records (simulation only).
  std::optional<double> velocity_estimate_rms_deg_s, velocity_estimate_max_deg_s;

  /// The true error true_j − ref_j over joints and settled records (simulation only): what the
  /// joints really do, free of the sensors' lag and steps.
  std::optional<double> true_rms_error_deg, true_max_abs_error_deg;
  std::optional<std::string> true_max_abs_error_joint;

  /// The share of the command each part of the law carried over the settled window: Σ of each
  /// term_<name>_duty over Σ of all of them (kControlTerms order; null without those columns).
  std::optional<PerControlTerm> term_shares;

  std::vector<JointMetrics> joints;  ///< kJointNames order, joints without columns left out

  std::array<std::optional<double>, kPadCount> max_pad_force_N;       ///< max |F|, whole session
  std::array<std::optional<double>, kPadCount> max_true_pad_force_N;  ///< simulation truth
  /// The interaction force as the supervisor judges it: ‖reading − the first record's reading‖
  /// (the first record is the attach check's frame, its tare), normal and — where the cells
  /// read it — shear together (docs/force.md). What a pad's limit bounds; comparable to the truth.
  std::array<std::optional<double>, kPadCount> max_interaction_force_N;

  std::vector<HoldMetrics> holds;
  std::optional<double> hold_peak_to_peak_max_deg;  ///< over holds and joints
  std::optional<double> hold_norm_amplitude_max_deg;
  std::optional<double> hold_true_peak_to_peak_max_deg;  ///< on the truth (simulation)
  std::optional<double> hold_true_norm_amplitude_max_deg;

  /// Stretches of records in mode `paused` (the operator's pause, or a force hold of the
  /// supervisor) and their total time (records × period). Null without a mode column.
  std::optional<std::uint64_t> pauses;
  std::optional<double> paused_s;

  std::vector<AxisMetrics> trunk_vs_plan;  ///< empty without trunk_* and plan_* columns
};

/// Eq. 31 of one record, or null when a column is missing or a value is not finite.
std::optional<double> mse_eq31(const StandardColumnIds& ids, const Schema& schema,
                               const std::byte* record);

/// Feeds records one by one (the recorder does so as it writes; the reader after the fact).
class MetricsAccumulator {
 public:
  MetricsAccumulator(const Schema& schema, double control_period_s, MetricsOptions options = {});

  void add(const std::byte* record);
  Metrics result() const;

 private:
  struct Stat {
    double sum_sq = 0.0;
    std::uint64_t n = 0;
    double max_abs = 0.0;
    double t_of_max = 0.0;
    void add(double value, double t);
    std::optional<double> rms() const;
    std::optional<double> max() const;
  };
  /// Extremes of every joint's error and of the error's norm over a hold's window.
  struct Spread {
    std::uint64_t samples = 0;
    std::array<double, kJointCount> min_deg{}, max_deg{};
    double norm_min = 0.0, norm_max = 0.0;
    void add(const std::array<double, kJointCount>& error_deg,
             const std::array<bool, kJointCount>& joints, double norm);
  };
  struct OpenHold {
    bool active = false;
    std::int32_t segment = -1;
    double start_s = 0.0, end_s = 0.0;
    Spread measured, truth;
  };
  void close_hold(std::vector<HoldMetrics>& holds, const OpenHold& hold) const;

  const Schema* schema_;
  StandardColumnIds ids_;
  double period_s_;
  MetricsOptions options_;
  std::array<bool, kJointCount> tracked_{};   ///< ref and meas recorded
  std::array<bool, kJointCount> velocity_{};  ///< vel_est and ref_vel recorded
  std::array<bool, kJointCount> truth_velocity_{};
  std::array<bool, kJointCount> truth_tracked_{};  ///< ref and true recorded
  bool any_truth_tracked_ = false;
  bool all_tracked_ = false;
  bool was_paused_ = false;
  /// The first record's pad channels (normal, shear x, shear y), the tare; NaN: not recorded.
  std::optional<std::array<std::array<double, 3>, kPadCount>> pad_tare_;

  Metrics m_;
  std::array<Stat, kJointCount> error_, velocity_error_, estimate_error_;
  Stat all_error_, all_velocity_error_, all_estimate_error_, all_true_error_;
  std::size_t true_error_joint_ = 0;
  PerControlTerm term_sums_{};
  bool any_term_ = false;
  std::array<Stat, kTrunkAxisCount> trunk_;
  std::optional<double> band_start_s_;
  std::uint64_t settled_judged_ = 0, settled_in_band_ = 0;  ///< for band_share_settled
  std::uint64_t band_records_ = 0;
  OpenHold hold_;
  std::vector<HoldMetrics> holds_;
};

/// Every record of a telemetry file through a MetricsAccumulator.
Metrics compute_metrics(const TelemetryFile& telemetry, MetricsOptions options = {});

/// The metrics as JSON (docs/sessions.md lists the keys); absent figures are null.
nlohmann::json metrics_json(const Metrics& metrics);

}  // namespace dorsa::sessions
