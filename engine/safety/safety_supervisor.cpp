#include "engine/safety/safety_supervisor.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

namespace dorsa::engine {

namespace {

/// Formats into a fixed buffer, cut to fit.
template <class... Args>
std::string_view put(std::span<char> buffer, fmt::format_string<Args...> format, Args&&... args) {
  const auto result =
      fmt::format_to_n(buffer.data(), buffer.size(), format, std::forward<Args>(args)...);
  return {buffer.data(), std::min(buffer.size(), result.size)};
}

}  // namespace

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
      return put(buffer, "{} read {:.2f} deg, beyond its mechanical limit {:.2f} deg",
                 kJointNames[a.index], a.value, a.limit);
    case SafetyReason::stale_sensors:
      return put(buffer, "no new sensor frame for {:.0f} ticks", a.value);
    case SafetyReason::invalid_reading:
      return a.index < kJointCount
                 ? put(buffer, "{} reads no number", kJointNames[a.index])
                 : put(buffer, "pad {} reads no number", a.index - kJointCount + 1);
    case SafetyReason::plant_fault:
      return put(buffer, "the plant reported a fault");
  }
  return put(buffer, "?");
}

std::string describe(const SafetyAssessment& a) {
  std::array<char, 160> buffer;
  return std::string(describe(a, buffer));
}

SafetySupervisor::SafetySupervisor(const SafetySettings& settings, const JointLimits& joint_limits)
    : settings_(settings), joint_limits_(joint_limits) {}

SafetyAssessment SafetySupervisor::assess(const SensorFrame& frame,
                                          const JointVector& reference_deg,
                                          const PadForces& force_limit_N, const PlantHealth& health,
                                          double dt_s) {
  // Faults first: nothing else can be judged on readings that cannot be trusted.
  if (health.fault != PlantFault::none)
    return {SafetyAction::fault, SafetyReason::plant_fault, 0, 0.0, 0.0};
  if (seen_frame_ && frame.sequence == last_sequence_) {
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
    if (!std::isfinite(frame.pad_force_N[p]))
      return {SafetyAction::fault, SafetyReason::invalid_reading, kJointCount + p, 0.0, 0.0};

  for (std::size_t j = 0; j < kJointCount; ++j) {
    const double angle = frame.angle_deg[j];
    const JointLimit& range = joint_limits_[j];
    if (angle > range.max_deg + settings_.joint_limit_margin_deg)
      return {SafetyAction::stop, SafetyReason::joint_range, j, angle, range.max_deg};
    if (angle < range.min_deg - settings_.joint_limit_margin_deg)
      return {SafetyAction::stop, SafetyReason::joint_range, j, angle, range.min_deg};
    const double error = std::abs(angle - reference_deg[j]);
    if (error > settings_.max_tracking_error_deg)
      return {SafetyAction::stop, SafetyReason::tracking_error, j, error,
              settings_.max_tracking_error_deg};
  }

  // Pad forces (§2.3: ‖F_ext‖ ≤ F⁺_ext): the worst pad relative to its own limit decides.
  std::size_t worst = 0;
  double worst_share = -1.0;
  bool all_below_resume = true;
  for (std::size_t p = 0; p < kPadCount; ++p) {
    const double share = std::abs(frame.pad_force_N[p]) / force_limit_N[p];
    if (share > worst_share) worst_share = share, worst = p;
    if (share > settings_.force_resume_fraction) all_below_resume = false;
  }
  if (worst_share > settings_.force_stop_fraction)
    return {SafetyAction::stop, SafetyReason::pad_force, worst, std::abs(frame.pad_force_N[worst]),
            force_limit_N[worst] * settings_.force_stop_fraction};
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
              std::abs(frame.pad_force_N[worst]),
              force_limit_N[worst] * settings_.force_resume_fraction,
              hold_elapsed_s_};
    return {SafetyAction::hold, SafetyReason::pad_force, worst, std::abs(frame.pad_force_N[worst]),
            force_limit_N[worst]};
  }
  return {};
}

}  // namespace dorsa::engine
