#include "sessions/metrics.hpp"

#include <algorithm>
#include <cmath>

#include "sessions/report_keys.hpp"
#include "sessions/telemetry_file.hpp"

namespace dorsa::sessions {

using nlohmann::json;

namespace {

double value(const Schema& schema, const std::byte* record, const std::optional<std::size_t>& id) {
  return read_value(schema, record, *id);
}

json optional_json(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}

}  // namespace

std::optional<double> mse_eq31(const StandardColumnIds& ids, const Schema& schema,
                               const std::byte* record) {
  double sum = 0.0;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    if (!ids.ref_deg[j] || !ids.meas_deg[j] || !ids.vel_est_deg_s[j] || !ids.ref_vel_deg_s[j])
      return std::nullopt;
    const double delta_a =
        value(schema, record, ids.meas_deg[j]) - value(schema, record, ids.ref_deg[j]);
    const double delta_b =
        value(schema, record, ids.vel_est_deg_s[j]) - value(schema, record, ids.ref_vel_deg_s[j]);
    if (!std::isfinite(delta_a) || !std::isfinite(delta_b)) return std::nullopt;
    sum += delta_a * delta_a + delta_b * delta_b;  // eq. 31: deg² + (deg/s)², as printed
  }
  return sum;
}

void MetricsAccumulator::Stat::add(double v, double t) {
  sum_sq += v * v;
  ++n;
  if (std::abs(v) > max_abs || n == 1) {
    max_abs = std::abs(v);
    t_of_max = t;
  }
}

std::optional<double> MetricsAccumulator::Stat::rms() const {
  if (n == 0) return std::nullopt;
  return std::sqrt(sum_sq / static_cast<double>(n));
}

std::optional<double> MetricsAccumulator::Stat::max() const {
  if (n == 0) return std::nullopt;
  return max_abs;
}

void MetricsAccumulator::Spread::add(const std::array<double, kJointCount>& error_deg,
                                     const std::array<bool, kJointCount>& joints, double norm) {
  for (std::size_t j = 0; j < kJointCount; ++j) {
    if (!joints[j]) continue;
    min_deg[j] = samples == 0 ? error_deg[j] : std::min(min_deg[j], error_deg[j]);
    max_deg[j] = samples == 0 ? error_deg[j] : std::max(max_deg[j], error_deg[j]);
  }
  norm_min = samples == 0 ? norm : std::min(norm_min, norm);
  norm_max = samples == 0 ? norm : std::max(norm_max, norm);
  ++samples;
}

MetricsAccumulator::MetricsAccumulator(const Schema& schema, double control_period_s,
                                       MetricsOptions options)
    : schema_(&schema),
      ids_(StandardColumnIds::resolve(schema)),
      period_s_(control_period_s),
      options_(options) {
  m_.options = options;
  m_.control_period_s = control_period_s;
  if (ids_.mode) {
    m_.pauses = 0;
    m_.paused_s = 0.0;
  }
  all_tracked_ = true;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    tracked_[j] = ids_.ref_deg[j] && ids_.meas_deg[j];
    velocity_[j] = ids_.vel_est_deg_s[j] && ids_.ref_vel_deg_s[j];
    truth_velocity_[j] = ids_.vel_est_deg_s[j] && ids_.true_vel_deg_s[j];
    truth_tracked_[j] = ids_.ref_deg[j] && ids_.true_deg[j];
    any_truth_tracked_ = any_truth_tracked_ || truth_tracked_[j];
    all_tracked_ = all_tracked_ && tracked_[j];
  }
}

void MetricsAccumulator::add(const std::byte* r) {
  const Schema& s = *schema_;
  const double t = ids_.t_s ? value(s, r, ids_.t_s) : static_cast<double>(m_.samples) * period_s_;
  const bool run = !ids_.mode || static_cast<std::int32_t>(value(s, r, ids_.mode)) ==
                                     static_cast<std::int32_t>(LoopMode::run);
  const bool settled = run && t >= options_.settle_s;
  const bool in_hold = ids_.hold && value(s, r, ids_.hold) != 0.0;
  const std::int32_t segment =
      ids_.segment ? static_cast<std::int32_t>(value(s, r, ids_.segment)) : -1;

  ++m_.samples;
  if (!m_.first_t_s) m_.first_t_s = t;
  m_.last_t_s = t;

  // Pauses: stretches of paused records (the operator's, or the supervisor's force holds).
  if (ids_.mode) {
    const bool paused = static_cast<std::int32_t>(value(s, r, ids_.mode)) ==
                        static_cast<std::int32_t>(LoopMode::paused);
    if (paused && !was_paused_) ++*m_.pauses;
    if (paused) *m_.paused_s += period_s_;
    was_paused_ = paused;
  }

  // δ_a of every tracked joint, its max and its norm.
  std::array<double, kJointCount> delta_a{};
  double max_abs_delta = 0.0, norm_sq = 0.0;
  bool any_tracked = false, finite = true;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    if (!tracked_[j]) continue;
    delta_a[j] = value(s, r, ids_.meas_deg[j]) - value(s, r, ids_.ref_deg[j]);
    if (!std::isfinite(delta_a[j])) {
      finite = false;
      continue;
    }
    any_tracked = true;
    max_abs_delta = std::max(max_abs_delta, std::abs(delta_a[j]));
    norm_sq += delta_a[j] * delta_a[j];
    if (settled) {
      error_[j].add(delta_a[j], t);
      all_error_.add(delta_a[j], t);
    }
    if (settled && velocity_[j]) {
      const double delta_b =
          value(s, r, ids_.vel_est_deg_s[j]) - value(s, r, ids_.ref_vel_deg_s[j]);
      if (std::isfinite(delta_b)) {
        velocity_error_[j].add(delta_b, t);
        all_velocity_error_.add(delta_b, t);
      }
    }
  }
  if (settled && any_tracked && finite) {
    ++settled_judged_;
    if (max_abs_delta <= options_.band_deg) ++settled_in_band_;
    const double norm = std::sqrt(norm_sq);
    if (!m_.error_norm_max_settled_deg || norm > *m_.error_norm_max_settled_deg)
      m_.error_norm_max_settled_deg = norm;
  }
  if (settled) {
    for (std::size_t j = 0; j < kJointCount; ++j) {
      if (!truth_velocity_[j]) continue;
      const double e = value(s, r, ids_.vel_est_deg_s[j]) - value(s, r, ids_.true_vel_deg_s[j]);
      if (!std::isfinite(e)) continue;
      estimate_error_[j].add(e, t);
      all_estimate_error_.add(e, t);
    }
    for (std::size_t j = 0; j < kJointCount; ++j) {
      if (!truth_tracked_[j]) continue;
      const double e = value(s, r, ids_.true_deg[j]) - value(s, r, ids_.ref_deg[j]);
      if (!std::isfinite(e)) continue;
      if (all_true_error_.n == 0 || std::abs(e) > all_true_error_.max_abs) true_error_joint_ = j;
      all_true_error_.add(e, t);
    }
    for (std::size_t k = 0; k < term_sums_.size(); ++k) {
      if (!ids_.term_duty[k]) continue;
      const double d = value(s, r, ids_.term_duty[k]);
      if (!std::isfinite(d)) continue;
      term_sums_[k] += std::abs(d);
      any_term_ = true;
    }
  }

  // Eq. 31.
  if (const std::optional<double> mse = mse_eq31(ids_, s, r)) {
    m_.mse_eq31_final = *mse;
    if (!m_.mse_eq31_max || *mse > *m_.mse_eq31_max) m_.mse_eq31_max = *mse;
    if (settled && (!m_.mse_eq31_max_settled || *mse > *m_.mse_eq31_max_settled)) {
      m_.mse_eq31_max_settled = *mse;
      m_.mse_eq31_max_settled_t_s = t;
    }
  }

  // Time to the band (§3.2): the start of the first stretch of in-band records, all in mode run,
  // that lasts band_dwell_s. Half a period of slack absorbs rounding of the record count.
  if (!m_.convergence_time_s && any_tracked) {
    if (run && finite && max_abs_delta <= options_.band_deg) {
      if (!band_start_s_) band_start_s_ = t;
      ++band_records_;
      if (static_cast<double>(band_records_) * period_s_ >= options_.band_dwell_s - 0.5 * period_s_)
        m_.convergence_time_s = band_start_s_;
    } else {
      band_start_s_.reset();
      band_records_ = 0;
    }
  }

  // Chattering in holds: a hold is a run of hold records with one segment index.
  if (hold_.active && (!in_hold || segment != hold_.segment)) {
    close_hold(holds_, hold_);
    hold_ = OpenHold{};
  }
  if (in_hold) {
    if (!hold_.active) {
      hold_.active = true;
      hold_.segment = segment;
      hold_.start_s = t;
    }
    hold_.end_s = t;
    const bool window = run && t >= hold_.start_s + options_.hold_skip_s;
    if (window && finite && any_tracked) hold_.measured.add(delta_a, tracked_, std::sqrt(norm_sq));
    // The same on the truth: the error the control law leaves, free of the ADC's steps.
    if (window && any_truth_tracked_) {
      std::array<double, kJointCount> true_error{};
      double true_norm_sq = 0.0;
      bool true_finite = true;
      for (std::size_t j = 0; j < kJointCount && true_finite; ++j) {
        if (!truth_tracked_[j]) continue;
        true_error[j] = value(s, r, ids_.true_deg[j]) - value(s, r, ids_.ref_deg[j]);
        true_finite = std::isfinite(true_error[j]);
        true_norm_sq += true_error[j] * true_error[j];
      }
      if (true_finite) hold_.truth.add(true_error, truth_tracked_, std::sqrt(true_norm_sq));
    }
  }

  // Pads: the largest force each pad saw, in any mode (a safety figure, not a tracking one).
  for (std::size_t p = 0; p < kPadCount; ++p) {
    for (auto [id, out] : {std::pair{ids_.pad_N[p], &m_.max_pad_force_N[p]},
                           std::pair{ids_.true_pad_N[p], &m_.max_true_pad_force_N[p]}}) {
      if (!id) continue;
      const double f = std::abs(value(s, r, id));
      if (std::isfinite(f) && (!*out || f > **out)) *out = f;
    }
  }
  {
    std::array<std::array<double, 3>, kPadCount> channels{};
    for (std::size_t p = 0; p < kPadCount; ++p)
      channels[p] = {value(s, r, ids_.pad_N[p]),
                     ids_.pad_shear_x_N[p] ? value(s, r, ids_.pad_shear_x_N[p]) : 0.0,
                     ids_.pad_shear_y_N[p] ? value(s, r, ids_.pad_shear_y_N[p]) : 0.0};
    if (!pad_tare_) pad_tare_ = channels;
    for (std::size_t p = 0; p < kPadCount; ++p) {
      if (!ids_.pad_N[p]) continue;
      const std::array<double, 3>& tare = (*pad_tare_)[p];
      const double f =
          std::hypot(channels[p][0] - tare[0], channels[p][1] - tare[1], channels[p][2] - tare[2]);
      std::optional<double>& out = m_.max_interaction_force_N[p];
      if (std::isfinite(f) && (!out || f > *out)) out = f;
    }
  }

  // The trunk against the planned posture.
  if (settled) {
    for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
      if (!ids_.trunk_deg[a] || !ids_.plan_deg[a]) continue;
      const double e = value(s, r, ids_.trunk_deg[a]) - value(s, r, ids_.plan_deg[a]);
      if (std::isfinite(e)) trunk_[a].add(e, t);
    }
    ++m_.settled_samples;
  }
}

void MetricsAccumulator::close_hold(std::vector<HoldMetrics>& holds, const OpenHold& hold) const {
  const Spread& measured = hold.measured;
  if (measured.samples < 2) return;  // a peak-to-peak needs two records
  HoldMetrics h;
  h.segment = hold.segment;
  h.start_s = hold.start_s;
  h.end_s = hold.end_s;
  h.samples = measured.samples;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    if (!tracked_[j]) continue;
    const double pp = measured.max_deg[j] - measured.min_deg[j];
    h.joint_peak_to_peak_deg[j] = pp;
    if (h.worst_joint.empty() || pp > h.max_peak_to_peak_deg) {
      h.max_peak_to_peak_deg = pp;
      h.worst_joint = std::string{kJointNames[j]};
    }
  }
  h.norm_peak_to_peak_deg = measured.norm_max - measured.norm_min;
  h.norm_amplitude_deg = 0.5 * h.norm_peak_to_peak_deg;

  const Spread& truth = hold.truth;
  if (truth.samples >= 2) {
    for (std::size_t j = 0; j < kJointCount; ++j) {
      if (!truth_tracked_[j]) continue;
      const double pp = truth.max_deg[j] - truth.min_deg[j];
      h.joint_true_peak_to_peak_deg[j] = pp;
      if (!h.true_max_peak_to_peak_deg || pp > *h.true_max_peak_to_peak_deg) {
        h.true_max_peak_to_peak_deg = pp;
        h.true_worst_joint = std::string{kJointNames[j]};
      }
    }
    h.true_norm_peak_to_peak_deg = truth.norm_max - truth.norm_min;
    h.true_norm_amplitude_deg = 0.5 * *h.true_norm_peak_to_peak_deg;
  }
  holds.push_back(std::move(h));
}

Metrics MetricsAccumulator::result() const {
  Metrics m = m_;
  m.holds = holds_;
  if (hold_.active) close_hold(m.holds, hold_);
  if (m.first_t_s) m.duration_s = *m.last_t_s - *m.first_t_s + period_s_;

  m.rms_error_deg = all_error_.rms();
  m.max_abs_error_deg = all_error_.max();
  m.rms_velocity_error_deg_s = all_velocity_error_.rms();
  m.max_abs_velocity_error_deg_s = all_velocity_error_.max();
  m.velocity_estimate_rms_deg_s = all_estimate_error_.rms();
  m.velocity_estimate_max_deg_s = all_estimate_error_.max();
  m.true_rms_error_deg = all_true_error_.rms();
  m.true_max_abs_error_deg = all_true_error_.max();
  if (all_true_error_.n > 0)
    m.true_max_abs_error_joint = std::string{kJointNames[true_error_joint_]};
  double term_total = 0.0;
  for (const double v : term_sums_)
    term_total += v;
  if (any_term_ && term_total > 0.0) {
    PerControlTerm shares{};
    for (std::size_t k = 0; k < shares.size(); ++k)
      shares[k] = term_sums_[k] / term_total;
    m.term_shares = shares;
  }
  if (settled_judged_ > 0)
    m.band_share_settled =
        static_cast<double>(settled_in_band_) / static_cast<double>(settled_judged_);
  if (all_error_.n > 0) {
    m.max_abs_error_t_s = all_error_.t_of_max;
    for (std::size_t j = 0; j < kJointCount; ++j)
      if (error_[j].n > 0 && error_[j].max_abs == all_error_.max_abs &&
          error_[j].t_of_max == all_error_.t_of_max) {
        m.max_abs_error_joint = std::string{kJointNames[j]};
        break;
      }
  }

  for (std::size_t j = 0; j < kJointCount; ++j) {
    if (!tracked_[j]) continue;
    JointMetrics jm;
    jm.name = std::string{kJointNames[j]};
    jm.rms_error_deg = error_[j].rms();
    jm.max_abs_error_deg = error_[j].max();
    jm.rms_velocity_error_deg_s = velocity_error_[j].rms();
    jm.max_abs_velocity_error_deg_s = velocity_error_[j].max();
    jm.velocity_estimate_rms_deg_s = estimate_error_[j].rms();
    jm.velocity_estimate_max_deg_s = estimate_error_[j].max();
    for (const HoldMetrics& h : m.holds) {
      if (h.joint_peak_to_peak_deg[j])
        jm.hold_peak_to_peak_deg =
            std::max(jm.hold_peak_to_peak_deg.value_or(0.0), *h.joint_peak_to_peak_deg[j]);
      if (h.joint_true_peak_to_peak_deg[j])
        jm.hold_true_peak_to_peak_deg = std::max(jm.hold_true_peak_to_peak_deg.value_or(0.0),
                                                 *h.joint_true_peak_to_peak_deg[j]);
    }
    m.joints.push_back(std::move(jm));
  }
  for (const HoldMetrics& h : m.holds) {
    m.hold_peak_to_peak_max_deg =
        std::max(m.hold_peak_to_peak_max_deg.value_or(0.0), h.max_peak_to_peak_deg);
    m.hold_norm_amplitude_max_deg =
        std::max(m.hold_norm_amplitude_max_deg.value_or(0.0), h.norm_amplitude_deg);
    if (h.true_max_peak_to_peak_deg)
      m.hold_true_peak_to_peak_max_deg =
          std::max(m.hold_true_peak_to_peak_max_deg.value_or(0.0), *h.true_max_peak_to_peak_deg);
    if (h.true_norm_amplitude_deg)
      m.hold_true_norm_amplitude_max_deg =
          std::max(m.hold_true_norm_amplitude_max_deg.value_or(0.0), *h.true_norm_amplitude_deg);
  }
  for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
    if (!ids_.trunk_deg[a] || !ids_.plan_deg[a]) continue;
    m.trunk_vs_plan.push_back(
        {std::string{axis_name(kTrunkAxes[a])}, trunk_[a].rms(), trunk_[a].max()});
  }
  return m;
}

Metrics compute_metrics(const TelemetryFile& telemetry, MetricsOptions options) {
  MetricsAccumulator accumulator{telemetry.schema(), telemetry.control_period_s(), options};
  telemetry.for_each([&](std::uint32_t, const std::byte* record) { accumulator.add(record); });
  return accumulator.result();
}

json metrics_json(const Metrics& m) {
  json joints = json::array();
  for (const JointMetrics& j : m.joints)
    joints.push_back(
        {{"name", j.name},
         {"rms_error_deg", optional_json(j.rms_error_deg)},
         {"max_abs_error_deg", optional_json(j.max_abs_error_deg)},
         {"rms_velocity_error_deg_s", optional_json(j.rms_velocity_error_deg_s)},
         {"max_abs_velocity_error_deg_s", optional_json(j.max_abs_velocity_error_deg_s)},
         {"velocity_estimate_rms_deg_s", optional_json(j.velocity_estimate_rms_deg_s)},
         {"velocity_estimate_max_deg_s", optional_json(j.velocity_estimate_max_deg_s)},
         {"hold_peak_to_peak_deg", optional_json(j.hold_peak_to_peak_deg)},
         {"hold_true_peak_to_peak_deg", optional_json(j.hold_true_peak_to_peak_deg)}});
  json holds = json::array();
  for (const HoldMetrics& h : m.holds)
    holds.push_back({{"segment", h.segment},
                     {"start_s", h.start_s},
                     {"end_s", h.end_s},
                     {"samples", h.samples},
                     {"max_peak_to_peak_deg", h.max_peak_to_peak_deg},
                     {"worst_joint", h.worst_joint},
                     {"norm_peak_to_peak_deg", h.norm_peak_to_peak_deg},
                     {"norm_amplitude_deg", h.norm_amplitude_deg},
                     {"true_max_peak_to_peak_deg", optional_json(h.true_max_peak_to_peak_deg)},
                     {"true_worst_joint",
                      h.true_max_peak_to_peak_deg ? json(h.true_worst_joint) : json(nullptr)},
                     {"true_norm_peak_to_peak_deg", optional_json(h.true_norm_peak_to_peak_deg)},
                     {"true_norm_amplitude_deg", optional_json(h.true_norm_amplitude_deg)}});
  json pads = json::array(), true_pads = json::array(), interaction = json::array();
  bool any_true_pad = false;
  for (std::size_t p = 0; p < kPadCount; ++p) {
    pads.push_back(optional_json(m.max_pad_force_N[p]));
    interaction.push_back(optional_json(m.max_interaction_force_N[p]));
    true_pads.push_back(optional_json(m.max_true_pad_force_N[p]));
    any_true_pad = any_true_pad || m.max_true_pad_force_N[p].has_value();
  }
  json trunk = json::array();
  for (const AxisMetrics& a : m.trunk_vs_plan)
    trunk.push_back({{"axis", a.axis},
                     {"rms_deg", optional_json(a.rms_deg)},
                     {"max_abs_deg", optional_json(a.max_abs_deg)}});
  json term_shares = nullptr;
  if (m.term_shares) {
    term_shares = json::object();
    for (const ControlTermInfo& t : kControlTerms)
      term_shares[std::string(t.name)] = (*m.term_shares)[static_cast<std::size_t>(t.value)];
  }
  return json{
      {key::settle_s, m.options.settle_s},
      {key::band_deg, m.options.band_deg},
      {key::band_dwell_s, m.options.band_dwell_s},
      {key::hold_skip_s, m.options.hold_skip_s},
      {key::control_period_s, m.control_period_s},
      {key::samples, m.samples},
      {key::settled_samples, m.settled_samples},
      {key::first_t_s, optional_json(m.first_t_s)},
      {key::last_t_s, optional_json(m.last_t_s)},
      {key::duration_s, m.duration_s},
      {key::mse_eq31_max_settled, optional_json(m.mse_eq31_max_settled)},
      {key::mse_eq31_max_settled_t_s, optional_json(m.mse_eq31_max_settled_t_s)},
      {key::mse_eq31_max, optional_json(m.mse_eq31_max)},
      {key::mse_eq31_final, optional_json(m.mse_eq31_final)},
      {key::rms_error_deg, optional_json(m.rms_error_deg)},
      {key::max_abs_error_deg, optional_json(m.max_abs_error_deg)},
      {key::max_abs_error_joint,
       m.max_abs_error_joint ? json(*m.max_abs_error_joint) : json(nullptr)},
      {key::max_abs_error_t_s, optional_json(m.max_abs_error_t_s)},
      {key::rms_velocity_error_deg_s, optional_json(m.rms_velocity_error_deg_s)},
      {key::max_abs_velocity_error_deg_s, optional_json(m.max_abs_velocity_error_deg_s)},
      {key::convergence_time_s, optional_json(m.convergence_time_s)},
      {key::band_share_settled, optional_json(m.band_share_settled)},
      {key::error_norm_max_settled_deg, optional_json(m.error_norm_max_settled_deg)},
      {key::velocity_estimate_rms_deg_s, optional_json(m.velocity_estimate_rms_deg_s)},
      {key::velocity_estimate_max_deg_s, optional_json(m.velocity_estimate_max_deg_s)},
      {key::true_rms_error_deg, optional_json(m.true_rms_error_deg)},
      {key::true_max_abs_error_deg, optional_json(m.true_max_abs_error_deg)},
      {key::true_max_abs_error_joint,
       m.true_max_abs_error_joint ? json(*m.true_max_abs_error_joint) : json(nullptr)},
      {key::term_shares, term_shares},
      {key::joints, joints},
      {key::max_pad_force_N, pads},
      {key::max_true_pad_force_N, any_true_pad ? true_pads : json(nullptr)},
      {key::max_interaction_force_N, interaction},
      {key::holds, holds},
      {key::hold_peak_to_peak_max_deg, optional_json(m.hold_peak_to_peak_max_deg)},
      {key::hold_norm_amplitude_max_deg, optional_json(m.hold_norm_amplitude_max_deg)},
      {key::hold_true_peak_to_peak_max_deg, optional_json(m.hold_true_peak_to_peak_max_deg)},
      {key::hold_true_norm_amplitude_max_deg, optional_json(m.hold_true_norm_amplitude_max_deg)},
      {key::pauses, m.pauses ? json(*m.pauses) : json(nullptr)},
      {key::paused_s, optional_json(m.paused_s)},
      {key::trunk_vs_plan, trunk},
  };
}

}  // namespace dorsa::sessions
