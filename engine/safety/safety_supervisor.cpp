#include "engine/safety/safety_supervisor.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/LU>
#include <fmt/format.h>

#include "dsl/plan/posture.hpp"

namespace dorsa::engine {

namespace {

/// Formats into a fixed buffer, cut to fit.
template <class... Args>
std::string_view put(std::span<char> buffer, fmt::format_string<Args...> format, Args&&... args) {
  const auto result =
      fmt::format_to_n(buffer.data(), buffer.size(), format, std::forward<Args>(args)...);
  return {buffer.data(), std::min(buffer.size(), result.size)};
}

constexpr std::array<std::string_view, 3> kAxisNames{"flexion", "side flexion", "rotation"};

}  // namespace

std::string_view stop_category_name(StopCategory category) {
  switch (category) {
    case StopCategory::none:
      return "none";
    case StopCategory::category_0:
      return "category 0";
    case StopCategory::category_1:
      return "category 1";
    case StopCategory::category_2:
      return "category 2";
  }
  return "?";
}

StopCategory stop_category(SafetyAction action) {
  switch (action) {
    case SafetyAction::proceed:
      return StopCategory::none;
    case SafetyAction::hold:
      return StopCategory::category_2;
    case SafetyAction::stop:
      return StopCategory::category_1;
    case SafetyAction::fault:
      return StopCategory::category_0;
  }
  return StopCategory::category_0;
}

std::string_view safety_reason_name(SafetyReason reason) {
  switch (reason) {
    case SafetyReason::none:
      return "none";
    case SafetyReason::pad_force:
      return "pad_force";
    case SafetyReason::force_hold_expired:
      return "force_hold_expired";
    case SafetyReason::tracking_error:
      return "tracking_error";
    case SafetyReason::joint_range:
      return "joint_range";
    case SafetyReason::stale_sensors:
      return "stale_sensors";
    case SafetyReason::invalid_reading:
      return "invalid_reading";
    case SafetyReason::plant_fault:
      return "plant_fault";
    case SafetyReason::joint_speed:
      return "joint_speed";
    case SafetyReason::trunk_speed:
      return "trunk_speed";
    case SafetyReason::sensor_jump:
      return "sensor_jump";
    case SafetyReason::sensor_stuck:
      return "sensor_stuck";
    case SafetyReason::saturation:
      return "saturation";
    case SafetyReason::drive_unresponsive:
      return "drive_unresponsive";
    case SafetyReason::contact_lost:
      return "contact_lost";
    case SafetyReason::pad_ceiling:
      return "pad_ceiling";
    case SafetyReason::not_attached:
      return "not_attached";
    case SafetyReason::start_too_far:
      return "start_too_far";
    case SafetyReason::start_off_map:
      return "start_off_map";
  }
  return "?";
}

std::string_view describe(const SafetyAssessment& a, std::span<char> buffer) {
  switch (a.reason) {
    case SafetyReason::none:
      return "ok";
    case SafetyReason::pad_force:
      return put(buffer, "pad {} ({}) {:.1f} N, limit {:.1f} N", a.index + 1, pad_name(a.index),
                 a.value, a.limit);
    case SafetyReason::force_hold_expired:
      return put(buffer,
                 "pad {} ({}) still {:.1f} N after {:.1f} s of force hold; the therapy resumes "
                 "only once every pad is below {:.1f} N",
                 a.index + 1, pad_name(a.index), a.value, a.held_s, a.limit);
    case SafetyReason::tracking_error:
      return put(buffer, "{} {:.2f} deg from its reference (at most {:.2f})", kJointNames[a.index],
                 a.value, a.limit);
    case SafetyReason::joint_range:
      return put(buffer,
                 "{} read {:.2f} deg, beyond its mechanical limit {:.2f} deg: the potentiometer "
                 "cannot be trusted",
                 kJointNames[a.index], a.value, a.limit);
    case SafetyReason::stale_sensors:
      return put(buffer, "no new sensor frame for {:.0f} ticks", a.value);
    case SafetyReason::invalid_reading:
      return a.index < kJointCount
                 ? put(buffer, "{} reads no number", kJointNames[a.index])
                 : put(buffer, "pad {} reads no number", a.index - kJointCount + 1);
    case SafetyReason::plant_fault:
      return put(buffer, "the plant reported a fault");
    case SafetyReason::joint_speed:
      return put(buffer, "{} moving at {:.1f} deg/s, at most {:.1f} deg/s", kJointNames[a.index],
                 a.value, a.limit);
    case SafetyReason::trunk_speed:
      return put(buffer, "trunk {} moving at {:.1f} deg/s, at most {:.1f} deg/s",
                 kAxisNames[a.index], a.value, a.limit);
    case SafetyReason::sensor_jump:
      return put(buffer,
                 "{}'s potentiometer jumped {:.2f} deg in one tick; its motor can move it at most "
                 "{:.2f} deg",
                 kJointNames[a.index], a.value, a.limit);
    case SafetyReason::sensor_stuck:
      return put(buffer,
                 "{}'s reading has not changed while its reference moved {:.2f} deg (at most "
                 "{:.2f}): its potentiometer is stuck or the joint is blocked",
                 kJointNames[a.index], a.value, a.limit);
    case SafetyReason::saturation:
      return put(buffer,
                 "{:.0f} drive(s) saturated for {:.2f} s without a break (at most {:.2f} s)",
                 static_cast<double>(a.index), a.value, a.limit);
    case SafetyReason::drive_unresponsive:
      return put(buffer,
                 "{}'s drive does not respond: {:.0f} % of its stall torque commanded (at least "
                 "{:.0f} %) for {:.2f} s, its joint still behind its reference: a dead motor or "
                 "driver",
                 kJointNames[a.index], 100.0 * a.value, 100.0 * a.limit, a.held_s);
    case SafetyReason::contact_lost:
      return put(buffer, "pad {} ({}) lost contact: reads {:.1f} N, below {:.1f} N for {:.2f} s",
                 a.index + 1, pad_name(a.index), a.value, a.limit, a.held_s);
    case SafetyReason::pad_ceiling:
      return put(buffer,
                 "pad {} ({}) reads {:.1f} N, above the {:.0f} N ISO/TS 15066 ceiling of its "
                 "region: a collision or a broken sensor",
                 a.index + 1, pad_name(a.index), a.value, a.limit);
    case SafetyReason::not_attached:
      return put(buffer,
                 "pad {} ({}) reads {:.1f} N before the first movement, outside the attach window "
                 "[{:.1f}, {:.1f}] N: strap it and check its sensor",
                 a.index + 1, pad_name(a.index), a.value, a.limit, a.held_s);
    case SafetyReason::start_too_far:
      return put(buffer,
                 "the orthosis reads trunk {} {:.1f} deg from the plan's start, more than the "
                 "{:.1f} deg a start ramp covers: check the orthosis and its sensors",
                 kAxisNames[a.index], a.value, a.limit);
    case SafetyReason::start_off_map:
      return put(buffer,
                 "{} is {:.1f} deg off the posture the column reads, more than the {:.1f} deg a "
                 "start ramp takes along (an arm moved by hand, a strap slipped): refit the "
                 "orthosis, then start again",
                 kJointNames[a.index], a.value, a.limit);
  }
  return put(buffer, "?");
}

std::string describe(const SafetyAssessment& a) {
  std::array<char, 200> buffer;
  return std::string(describe(a, buffer));
}

SupervisedMachine supervised_machine(const KinematicMap& map,
                                     const JointVector& max_motor_speed_deg_s) {
  SupervisedMachine machine;
  machine.range = map.limits();
  machine.max_motor_speed_deg_s = max_motor_speed_deg_s;
  const JointVector neutral = map.joints_deg(kNeutral);
  Eigen::Matrix<double, 5, 3> column_per_axis;
  for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
    TrunkPosture one_degree;
    one_degree[kTrunkAxes[a]] = 1.0;
    column_per_axis.col(static_cast<Eigen::Index>(a)) =
        (map.joints_deg(one_degree) - neutral).tail<kColumnJointCount>();
  }
  const Eigen::Matrix3d normal = column_per_axis.transpose() * column_per_axis;
  if (std::abs(normal.determinant()) > 1e-12)
    machine.trunk_from_column = normal.inverse() * column_per_axis.transpose();
  return machine;
}

SafetySupervisor::SafetySupervisor(const SafetySettings& settings, const JointLimits& joint_limits)
    : SafetySupervisor(settings, SupervisedMachine{joint_limits, JointVector::Zero(),
                                                   Eigen::Matrix<double, 3, 5>::Zero()}) {}

SafetySupervisor::SafetySupervisor(const SafetySettings& settings, const SupervisedMachine& machine)
    : settings_(settings), machine_(machine) {}

void SafetySupervisor::set_planned_joint_speeds(const JointVector& peak_deg_s) {
  planned_speed_deg_s_ = peak_deg_s;
  speed_rule_ = true;
}

SafetyAssessment SafetySupervisor::attach(const SensorFrame& frame) {
  for (std::size_t p = 0; p < kPadCount; ++p) {
    const double f = frame.pad_force_N[p];
    if (!(f >= settings_.attach_min_N && f <= settings_.attach_max_N))
      return {SafetyAction::stop,     SafetyReason::not_attached, p, f,
              settings_.attach_min_N, settings_.attach_max_N};
  }
  tare_N_ = frame.pad_force_N;
  // Shear is tared too: a dummy that carries nothing hangs part of its weight on the pads
  // along the skin before anything moves, and that load is no more f_ext than the preload.
  tare_shear_x_N_ = frame.pad_shear_sensed ? frame.pad_shear_x_N : PadForces{};
  tare_shear_y_N_ = frame.pad_shear_sensed ? frame.pad_shear_y_N : PadForces{};
  contact_rule_ = true;
  return {};
}

void SafetySupervisor::attach_without_body() {
  tare_N_ = PadForces{};
  tare_shear_x_N_ = PadForces{};
  tare_shear_y_N_ = PadForces{};
  contact_rule_ = false;
}

PadForces SafetySupervisor::interaction_force_N(const SensorFrame& frame) const {
  PadForces f;
  for (std::size_t p = 0; p < kPadCount; ++p)
    f[p] = frame.pad_force_N[p] - tare_N_[p];
  return f;
}

PadForces SafetySupervisor::interaction_magnitude_N(const SensorFrame& frame) const {
  PadForces f;
  for (std::size_t p = 0; p < kPadCount; ++p) {
    const double normal = frame.pad_force_N[p] - tare_N_[p];
    f[p] = frame.pad_shear_sensed ? std::hypot(normal, frame.pad_shear_x_N[p] - tare_shear_x_N_[p],
                                               frame.pad_shear_y_N[p] - tare_shear_y_N_[p])
                                  : std::abs(normal);
  }
  return f;
}

PadForces SafetySupervisor::interaction_shear_x_N(const SensorFrame& frame) const {
  PadForces f{};
  if (frame.pad_shear_sensed)
    for (std::size_t p = 0; p < kPadCount; ++p)
      f[p] = frame.pad_shear_x_N[p] - tare_shear_x_N_[p];
  return f;
}

PadForces SafetySupervisor::interaction_shear_y_N(const SensorFrame& frame) const {
  PadForces f{};
  if (frame.pad_shear_sensed)
    for (std::size_t p = 0; p < kPadCount; ++p)
      f[p] = frame.pad_shear_y_N[p] - tare_shear_y_N_[p];
  return f;
}

void SafetySupervisor::restart() {
  holding_ = false;
  hold_elapsed_s_ = 0.0;
  history_count_ = 0;
  reference_seen_ = false;
  travel_since_change_deg_.setZero();
  saturated_s_ = 0.0;
  unresponsive_s_.setZero();
  contact_lost_s_.fill(0.0);
}

SafetyAssessment SafetySupervisor::assess(const SensorFrame& frame,
                                          const JointVector& reference_deg,
                                          const PadForces& force_limit_N, const PlantHealth& health,
                                          double dt_s) {
  return assess(SupervisorInput{frame, reference_deg, force_limit_N, health, dt_s});
}

SafetyAssessment SafetySupervisor::assess(const SupervisorInput& in) {
  const SensorFrame& frame = in.frame;
  const double dt_s = in.dt_s;
  // Faults first: nothing else can be judged on readings that cannot be trusted.
  if (in.health.fault != PlantFault::none)
    return {SafetyAction::fault, SafetyReason::plant_fault, 0, 0.0, 0.0};
  const bool fresh = !seen_frame_ || frame.sequence != last_sequence_;
  if (!fresh) {
    if (++stale_frames_ > settings_.max_stale_frames)
      return {SafetyAction::fault, SafetyReason::stale_sensors, 0,
              static_cast<double>(stale_frames_), static_cast<double>(settings_.max_stale_frames)};
  } else {
    stale_frames_ = 0;
  }
  seen_frame_ = true;
  last_sequence_ = frame.sequence;
  for (std::size_t j = 0; j < kJointCount; ++j)
    if (!std::isfinite(frame.angle_deg[j]))
      return {SafetyAction::fault, SafetyReason::invalid_reading, j, 0.0, 0.0};
  for (std::size_t p = 0; p < kPadCount; ++p)
    if (!std::isfinite(frame.pad_force_N[p]) ||
        (frame.pad_shear_sensed &&
         !(std::isfinite(frame.pad_shear_x_N[p]) && std::isfinite(frame.pad_shear_y_N[p]))))
      return {SafetyAction::fault, SafetyReason::invalid_reading, kJointCount + p, 0.0, 0.0};

  // Plausibility of the potentiometers (category 0: control on a reading that lies is
  // impossible). A joint cannot pass its mechanical stop, nor move faster than its motor.
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const double angle = frame.angle_deg[j];
    const JointLimit& range = machine_.range[j];
    if (angle > range.max_deg + settings_.joint_limit_margin_deg)
      return {SafetyAction::fault, SafetyReason::joint_range, j, angle, range.max_deg};
    if (angle < range.min_deg - settings_.joint_limit_margin_deg)
      return {SafetyAction::fault, SafetyReason::joint_range, j, angle, range.min_deg};
  }
  const std::size_t previous = (history_next_ + kHistory - 1) % kHistory;
  if (fresh && history_count_ > 0) {
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const double motor = machine_.max_motor_speed_deg_s[static_cast<Eigen::Index>(j)];
      if (motor <= 0.0) continue;
      const double step = std::abs(frame.angle_deg[j] - history_[previous][j]);
      const double most = settings_.jump_factor * motor * dt_s;
      if (step > most) return {SafetyAction::fault, SafetyReason::sensor_jump, j, step, most};
    }
  }
  // Stuck: a reading that does not change at all while the reference it is driven along has
  // travelled stuck_travel_deg (a live potentiometer changes by an ADC step long before).
  if (in.driving && reference_seen_) {
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const auto i = static_cast<Eigen::Index>(j);
      if (frame.angle_deg[i] != frozen_at_deg_[i]) {
        frozen_at_deg_[i] = frame.angle_deg[i];
        travel_since_change_deg_[i] = 0.0;
        continue;
      }
      travel_since_change_deg_[i] += std::abs(in.reference_deg[i] - last_reference_deg_[i]);
      if (travel_since_change_deg_[i] > settings_.stuck_travel_deg)
        return {SafetyAction::fault, SafetyReason::sensor_stuck, j, travel_since_change_deg_[i],
                settings_.stuck_travel_deg};
    }
  } else {
    frozen_at_deg_ = frame.angle_deg;
    travel_since_change_deg_.setZero();
  }
  last_reference_deg_ = in.reference_deg;
  reference_seen_ = true;
  if (fresh) {
    history_[history_next_] = frame.angle_deg;
    history_t_s_[history_next_] = frame.t_s;
    history_reference_[history_next_] = in.reference_deg;
    history_beyond_[history_next_] =
        in.beyond_plan_deg_s ? in.beyond_plan_deg_s->cwiseAbs().eval() : JointVector::Zero();
    history_duty_[history_next_] = in.commanded_duty ? *in.commanded_duty : JointVector::Zero();
    history_next_ = (history_next_ + 1) % kHistory;
    history_count_ = std::min(history_count_ + 1, kHistory);
  }
  // A pad reading above its region's ceiling is a collision or a broken cell: cut at once.
  // The raw reading's magnitude (preload and all): the ceiling is what the body bears.
  for (std::size_t p = 0; p < kPadCount; ++p) {
    const double ceiling = iso_ts_15066_quasi_static_N(pad_region(p));
    const double felt =
        frame.pad_shear_sensed
            ? std::hypot(frame.pad_force_N[p], frame.pad_shear_x_N[p], frame.pad_shear_y_N[p])
            : std::abs(frame.pad_force_N[p]);
    if (felt > ceiling) return {SafetyAction::fault, SafetyReason::pad_ceiling, p, felt, ceiling};
  }

  // Limits (category 1: the controllers still work, decelerate along the path).
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const double error = std::abs(frame.angle_deg[j] - in.reference_deg[j]);
    if (error > settings_.max_tracking_error_deg)
      return {SafetyAction::stop, SafetyReason::tracking_error, j, error,
              settings_.max_tracking_error_deg};
  }
  const auto window = static_cast<std::size_t>(std::lround(settings_.speed_window_s / dt_s));
  JointVector rate = JointVector::Zero();  // each joint's measured speed over the window
  bool rated = false;
  if (window >= 1 && window < kHistory && history_count_ > window) {
    const std::size_t newest = (history_next_ + kHistory - 1) % kHistory;
    const std::size_t oldest = (history_next_ + kHistory - 1 - window) % kHistory;
    // Over the readings' own time stamps where the plant gives them: a frame lost on a link
    // (or a master's late tick) must not make the window look shorter than the motion took.
    const double stamped_s = history_t_s_[newest] - history_t_s_[oldest];
    const double span_s = stamped_s > 0.0 ? stamped_s : static_cast<double>(window) * dt_s;
    rate = (history_[newest] - history_[oldest]) / span_s;
    rated = true;
    // What the loop commanded beyond the plan (the eq. 4 yield giving way) within the window is
    // motion asked for, not a runaway: its largest size is allowed on top of the plan's.
    JointVector beyond = JointVector::Zero();
    for (std::size_t k = 0; k <= window; ++k)
      beyond = beyond.cwiseMax(history_beyond_[(history_next_ + kHistory - 1 - k) % kHistory]);
    if (speed_rule_)
      for (std::size_t j = 0; j < kJointCount; ++j) {
        const auto i = static_cast<Eigen::Index>(j);
        // A joint closing an error it had at the window's start may move as fast as closing it
        // within the window takes (a displaced start, a restart): a runaway moves away from
        // its reference and gets no such allowance.
        const double behind_deg = history_reference_[oldest][i] - history_[oldest][i];
        const double closing_deg_s =
            behind_deg * rate[i] > 0.0 ? std::abs(behind_deg) / span_s : 0.0;
        const double most = settings_.joint_speed_factor * planned_speed_deg_s_[i] +
                            settings_.joint_speed_margin_deg_s + closing_deg_s + beyond[i];
        if (std::abs(rate[i]) > most)
          return {SafetyAction::stop, SafetyReason::joint_speed, j, std::abs(rate[i]), most};
      }
    if (in.trunk_speed_limit_deg_s > 0.0 && !machine_.trunk_from_column.isZero()) {
      const Eigen::Matrix<double, 3, 1> trunk =
          machine_.trunk_from_column * rate.tail<kColumnJointCount>();
      const Eigen::Matrix<double, 3, 1> trunk_beyond =
          machine_.trunk_from_column.cwiseAbs() * beyond.tail<kColumnJointCount>();
      for (std::size_t a = 0; a < 3; ++a) {
        const auto i = static_cast<Eigen::Index>(a);
        const double most =
            settings_.trunk_speed_factor * in.trunk_speed_limit_deg_s + trunk_beyond[i];
        if (std::abs(trunk[i]) > most)
          return {SafetyAction::stop, SafetyReason::trunk_speed, a, std::abs(trunk[i]), most};
      }
    }
  }
  saturated_s_ = in.driving && in.saturated_joints > 0 ? saturated_s_ + dt_s : 0.0;
  if (saturated_s_ > settings_.max_saturation_s)
    return {SafetyAction::stop, SafetyReason::saturation, in.saturated_joints, saturated_s_,
            settings_.max_saturation_s};
  // A drive that does not respond (a dead motor or driver). The motor model gives its joint
  // torque as τ = τ_stall·(d − ω/ω_nl) (engine/model/dc_motor.hpp, models/motors.toml), so
  // d − ω/ω_nl is the share of its stall torque the drive was asked for at the measured speed.
  // A healthy drive asked for that much moves its joint onto the reference or holds against a
  // load; one whose joint stays behind the reference in the very direction it pushes, tick
  // after tick, is not delivering it. The orthosis is over-actuated: the pads and the other
  // joints drag a dead joint along inside the tracking bound, so only the command betrays it.
  // Duty and lag are averaged over the speed window, as the speed is (the model is linear, so
  // the means obey it too): a relay controller's ±duty in a limit cycle around the reference
  // (the published scheme) is no sustained push. A leaky count (up while so, down as fast
  // otherwise): one ADC step across the error bound neither starts it afresh nor trips it.
  if (in.driving && in.commanded_duty != nullptr && rated) {
    JointVector mean_duty = JointVector::Zero();
    JointVector mean_behind_deg = JointVector::Zero();
    for (std::size_t k = 0; k < window; ++k) {  // the duties that made the window's motion
      const std::size_t at = (history_next_ + kHistory - 1 - k) % kHistory;
      mean_duty += history_duty_[at];
      mean_behind_deg += history_reference_[at] - history_[at];
    }
    mean_duty /= static_cast<double>(window);
    mean_behind_deg /= static_cast<double>(window);
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const auto i = static_cast<Eigen::Index>(j);
      const double no_load_deg_s = machine_.max_motor_speed_deg_s[i];
      if (no_load_deg_s <= 0.0) continue;
      const double effort = mean_duty[i] - rate[i] / no_load_deg_s;
      const double behind_deg = mean_behind_deg[i] * (effort >= 0.0 ? 1.0 : -1.0);
      const bool unanswered = std::abs(effort) >= settings_.unresponsive_effort &&
                              behind_deg >= settings_.unresponsive_error_deg;
      unresponsive_s_[i] =
          unanswered ? unresponsive_s_[i] + dt_s : std::max(0.0, unresponsive_s_[i] - dt_s);
      if (unresponsive_s_[i] > settings_.unresponsive_s)
        return {SafetyAction::stop, SafetyReason::drive_unresponsive, j,
                std::abs(effort),   settings_.unresponsive_effort,    unresponsive_s_[i]};
    }
  } else if (!in.driving) {
    unresponsive_s_.setZero();
  }
  if (contact_rule_ && settings_.contact_lost_s > 0.0)
    for (std::size_t p = 0; p < kPadCount; ++p) {
      contact_lost_s_[p] =
          frame.pad_force_N[p] < settings_.contact_lost_N ? contact_lost_s_[p] + dt_s : 0.0;
      if (contact_lost_s_[p] > settings_.contact_lost_s)
        return {SafetyAction::stop,   SafetyReason::contact_lost, p,
                frame.pad_force_N[p], settings_.contact_lost_N,   contact_lost_s_[p]};
    }

  // Pad forces (§2.3: ‖F_ext‖ ≤ F⁺_ext): the worst pad relative to its own limit decides. The
  // interaction force counts by its magnitude (a strap pulling hard loads the body as much as a
  // pad pressing, and shear as much as pressure where the cells read it).
  std::size_t worst = 0;
  double worst_share = -1.0;
  bool all_below_resume = true;
  const PadForces force = interaction_magnitude_N(frame);
  for (std::size_t p = 0; p < kPadCount; ++p) {
    const double share = std::abs(force[p]) / in.force_limit_N[p];
    if (share > worst_share) worst_share = share, worst = p;
    if (share > settings_.force_resume_fraction) all_below_resume = false;
  }
  if (worst_share > settings_.force_stop_fraction)
    return {SafetyAction::stop, SafetyReason::pad_force, worst, std::abs(force[worst]),
            in.force_limit_N[worst] * settings_.force_stop_fraction};
  if (worst_share > settings_.force_hold_fraction)
    holding_ = true;
  else if (holding_ && all_below_resume)
    holding_ = false, hold_elapsed_s_ = 0.0;

  if (holding_) {
    hold_elapsed_s_ += dt_s;
    if (hold_elapsed_s_ > settings_.max_force_hold_s)
      return {SafetyAction::stop,
              SafetyReason::force_hold_expired,
              worst,
              std::abs(force[worst]),
              in.force_limit_N[worst] * settings_.force_resume_fraction,
              hold_elapsed_s_};
    return {SafetyAction::hold, SafetyReason::pad_force, worst, std::abs(force[worst]),
            in.force_limit_N[worst]};
  }
  return {};
}

}  // namespace dorsa::engine
