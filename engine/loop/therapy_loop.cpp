#include "engine/loop/therapy_loop.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <span>

#include <fmt/format.h>

#include "engine/force/force_yield.hpp"
#include "engine/force/return_to_neutral.hpp"
#include "engine/loop/plan_clock.hpp"
#include "engine/safety/restart_ramp.hpp"
#include "engine/safety/start_ramp.hpp"
#include "engine/safety/stop_sequence.hpp"
#include "engine/trajectory/posture_jacobian.hpp"

namespace dorsa::engine {
namespace {

/// Event messages are formatted into a fixed buffer on the control thread: no allocation.
class Message {
 public:
  template <class... Args>
  std::string_view operator()(fmt::format_string<Args...> format, Args&&... args) {
    const auto result =
        fmt::format_to_n(buffer_.data(), buffer_.size(), format, std::forward<Args>(args)...);
    return {buffer_.data(), std::min(buffer_.size(), result.size)};
  }
  std::span<char> buffer() { return buffer_; }

 private:
  std::array<char, 320> buffer_{};  // a protective stop: prefix, the cause (200), the slowing
};

}  // namespace

namespace {

/// Each joint's peak reference speed over the plan, for the supervisor's joint speed rule.
JointVector planned_peak_speeds(const ReferenceTrajectory& references, double period_s) {
  JointVector peak = JointVector::Zero();
  ReferenceCursor cursor;
  ReferenceSample sample;
  for (double t = references.start_s(); t <= references.end_s(); t += period_s) {
    references.at(t, cursor, sample);
    peak = peak.cwiseMax(sample.velocity_deg_s.cwiseAbs());
  }
  return peak;
}

/// The first segment after `after` that starts at neutral: where a plan goes on after an
/// abandoned movement has returned there (docs/force.md). None: the plan ends at neutral.
std::optional<std::size_t> next_from_neutral(const Plan& plan, std::size_t after) {
  for (std::size_t i = after + 1; i < plan.segments.size(); ++i) {
    const TrunkPosture& from = plan.segments[i].from;
    if (std::abs(from.flexion_deg) < 1e-9 && std::abs(from.side_flexion_deg) < 1e-9 &&
        std::abs(from.rotation_deg) < 1e-9)
      return i;
  }
  return std::nullopt;
}

constexpr std::array<std::string_view, 3> kTrunkAxisNames{"flexion", "side flexion", "rotation"};

double posture_distance_deg(const TrunkPosture& a, const TrunkPosture& b) {
  return std::max({std::abs(a.flexion_deg - b.flexion_deg),
                   std::abs(a.side_flexion_deg - b.side_flexion_deg),
                   std::abs(a.rotation_deg - b.rotation_deg)});
}

}  // namespace

LoopResult run_therapy(const LoopParts& parts, const LoopSettings& settings) {
  const double T = parts.controllers.sample_s();
  const Plan& plan = parts.plan;
  SafetySupervisor& supervisor = parts.supervisor;
  const SafetySettings& safety = supervisor.settings();
  PlanClock clock(settings.ramp_s);
  Pacer pacer(T, settings.realtime);
  Message message;
  StopSequence sequence(safety);
  RestartRamp restart_ramp;
  PlanClock ramp_clock(safety.protective_stop_s);  // the restart's own time, stoppable alike
  bool on_ramp = false;

  // The hybrid force part (docs/force.md): the yield of eq. 4 in posture space, and the return to
  // neutral of an abandoned movement, on a clock of its own (a stop slows it like any movement).
  const ForceSettings force = parts.force != nullptr ? *parts.force : ForceSettings{};
  const bool yield_on = parts.force != nullptr && force.yield && parts.map != nullptr;
  ForceYield yield(force);
  ForceYieldOutput yielded;
  PostureJacobian jacobian = PostureJacobian::Zero();         // the one in use
  PostureJacobian jacobian_target = PostureJacobian::Zero();  // the last evaluated
  TrunkPosture jacobian_at;
  bool have_jacobian = false;
  ReturnToNeutral back;
  PlanClock back_clock(safety.protective_stop_s);
  bool returning = false;
  bool abandon_ends_plan = false;
  std::size_t abandoned_segment = 0;
  double back_started_s = 0.0;
  JointVector back_velocity = JointVector::Zero();

  // Everything the tick touches is made here, before the first tick.
  ControllerState state;
  ControlOutput control;
  NominalTerms terms;
  ReferenceSample reference;
  ReferenceCursor cursor;
  JointVector reference_deg = JointVector::Zero();
  JointVector reference_velocity = JointVector::Zero();
  JointVector reference_acceleration = JointVector::Zero();
  const JointVector zero_duty = JointVector::Zero();
  SensorFrame control_frame;
  TickTelemetry tick;
  tick.has_truth = parts.truth != nullptr;

  LoopResult result;
  Message details;  // an event's structured details (JSON object text), beside its message
  double cut_s = 0.0;
  bool force_holding = false;
  bool operator_paused = false;
  std::int32_t last_segment = -2;
  std::uint64_t reported_overruns = 0;
  std::uint32_t stops_seen = parts.commands.stop_count();
  std::uint32_t emergencies_seen = parts.commands.emergency_count();
  std::uint32_t resumes_seen = parts.commands.resume_count();
  std::size_t last_saturated = 0;

  parts.sink.event(0.0, LoopEventKind::start,
                   message("{} segments, {:.1f} s, T = {} s, {}", plan.segments.size(),
                           parts.references.duration_s(), T,
                           settings.realtime ? "real time" : "as fast as possible"));
  const JointVector planned_peak_deg_s = planned_peak_speeds(parts.references, T);
  supervisor.set_planned_joint_speeds(planned_peak_deg_s);
  bool starting = false;       // on the start ramp (start_ramp.hpp): the plan clock waits
  bool on_start_path = false;  // … along the map (the return to neutral's path), not in joints
  ReturnToNeutral start_path;

  // The attach check (§2.1): before anything moves, every pad must press on the body.
  {
    const SensorFrame first = parts.plant.sense();
    if (settings.attach_check) {
      const SafetyAssessment attached = supervisor.attach(first);
      if (attached.reason == SafetyReason::not_attached) {
        result.outcome = LoopOutcome::refused;
        result.safety = attached;
        parts.plant.actuate(zero_duty);
        parts.sink.event(0.0, LoopEventKind::attach_refused, describe(attached, message.buffer()));
        return result;
      }
      parts.sink.event(
          0.0, LoopEventKind::attach,
          message("every pad attached: {:.1f} {:.1f} {:.1f} {:.1f} {:.1f} {:.1f} N (window "
                  "[{:.1f}, {:.1f}] N); forces count from these",
                  first.pad_force_N[0], first.pad_force_N[1], first.pad_force_N[2],
                  first.pad_force_N[3], first.pad_force_N[4], first.pad_force_N[5],
                  safety.attach_min_N, safety.attach_max_N));
    } else {
      supervisor.attach_without_body();
      parts.sink.event(0.0, LoopEventKind::attach,
                       "attach check skipped: the free orthosis, by the engineer's option");
    }

    // The start ramp: from where the orthosis IS to the plan's first reference, before the
    // plan clock runs; a posture too far to ramp is refused before anything moves.
    if (settings.start_ramp) {
      parts.references.at(clock.plan_time_s(), cursor, reference);
      const Segment* first_segment = plan.segments.empty() ? nullptr : &plan.segments.front();
      const SupervisedMachine& machine = supervisor.machine();
      // The trunk's rates (and posture) from the column's: the supervisor's, or, for one that
      // was given only the joints' ranges (a device), the same inverse of the map's column rows.
      const Eigen::Matrix<double, 3, 5> trunk_from_column =
          machine.trunk_from_column.isZero() && parts.map != nullptr
              ? supervised_machine(*parts.map, JointVector::Zero()).trunk_from_column
              : machine.trunk_from_column;
      // Along the map where there is one and the plan starts at neutral (every checked therapy
      // does): the posture from the column's readings (linear rows: exact), and the joints'
      // off-map part, which fades along the path.
      const TrunkPosture start_posture =
          first_segment != nullptr ? first_segment->from : TrunkPosture{};
      const bool along_map = parts.map != nullptr && !trunk_from_column.isZero() &&
                             posture_distance_deg(start_posture, TrunkPosture{}) < 1e-9;
      TrunkPosture measured_posture;
      double off_map_deg = 0.0;
      Eigen::Index off_map_joint = 0;
      if (along_map) {
        const Eigen::Matrix<double, 3, 1> trunk =
            trunk_from_column * first.angle_deg.tail<kColumnJointCount>();
        measured_posture = {trunk[0], trunk[1], trunk[2]};
        // Beyond the bound it is refused anyway: the map is not asked about such a posture.
        if (posture_distance_deg(measured_posture, start_posture) <= safety.start_ramp_max_deg)
          off_map_deg = (first.angle_deg - parts.map->joints_deg(measured_posture))
                            .cwiseAbs()
                            .maxCoeff(&off_map_joint);
      }
      const StartRampInput input{first.angle_deg,
                                 reference.position_deg,
                                 machine.range,
                                 planned_peak_deg_s,
                                 trunk_from_column,
                                 first_segment != nullptr ? first_segment->speed_limit_deg_s : 0.0,
                                 along_map ? &measured_posture : nullptr,
                                 start_posture,
                                 off_map_deg,
                                 static_cast<std::size_t>(off_map_joint)};
      const StartRampDecision start = decide_start_ramp(input, safety);
      if (start.verdict == StartRampVerdict::outside_range ||
          start.verdict == StartRampVerdict::too_far ||
          start.verdict == StartRampVerdict::off_map) {
        const JointLimit& range = machine.range[start.joint];
        result.outcome = LoopOutcome::refused;
        if (start.verdict == StartRampVerdict::too_far)
          result.safety = {SafetyAction::fault, SafetyReason::start_too_far, start.axis,
                           start.posture_distance_deg, safety.start_ramp_max_deg};
        else if (start.verdict == StartRampVerdict::off_map)
          result.safety = {SafetyAction::fault, SafetyReason::start_off_map, start.joint,
                           start.distance_deg, safety.start_ramp_max_off_map_deg};
        else
          result.safety = {SafetyAction::fault, SafetyReason::joint_range, start.joint,
                           start.distance_deg,
                           start.distance_deg > range.max_deg ? range.max_deg : range.min_deg};
        parts.plant.actuate(zero_duty);
        parts.sink.event(
            0.0, LoopEventKind::start_refused,
            message("the therapy does not start: {}", describe(result.safety, details.buffer())));
        return result;
      }
      if (start.verdict == StartRampVerdict::ramp) {
        if (along_map)
          start_path.begin(*parts.map, measured_posture, first.angle_deg, start.duration_s);
        else
          restart_ramp.begin(first.angle_deg, reference.position_deg, start.duration_s);
        on_start_path = along_map;
        on_ramp = true;
        starting = true;
        sequence.begin_on_ramp();
        parts.sink.event_with_details(
            0.0, LoopEventKind::start_ramp,
            message("off the plan's start by up to {:.2f} deg ({}; trunk {:.1f} {:.1f} {:.1f} "
                    "deg): {} to the start over {:.2f} s (set by {}{}{}), then the plan",
                    start.distance_deg, kJointNames[start.joint], measured_posture.flexion_deg,
                    measured_posture.side_flexion_deg, measured_posture.rotation_deg,
                    along_map ? "along the map" : "in joint space", start.duration_s,
                    start.at_minimum ? "restart_ramp_s"
                    : start.trunk    ? "trunk "
                                     : "",
                    start.at_minimum ? ""
                    : start.trunk    ? kTrunkAxisNames[start.limiting]
                                     : kJointNames[start.limiting],
                    start.at_minimum ? "" : "'s speed rule"),
            details("{{\"distance_deg\": {:.3f}, \"joint\": \"{}\", \"duration_s\": {:.3f}, "
                    "\"posture_deg\": [{:.2f}, {:.2f}, {:.2f}], \"off_map_deg\": {:.3f}}}",
                    start.distance_deg, kJointNames[start.joint], start.duration_s,
                    measured_posture.flexion_deg, measured_posture.side_flexion_deg,
                    measured_posture.rotation_deg, off_map_deg));
      }
    }
  }

  JointVector ramp_velocity = JointVector::Zero();
  const auto sample_ramp = [&] {
    const double r = ramp_clock.rate();
    if (on_start_path)
      start_path.sample(ramp_clock.plan_time_s(), reference_deg, ramp_velocity,
                        reference_acceleration);
    else
      restart_ramp.sample(ramp_clock.plan_time_s(), reference_deg, ramp_velocity,
                          reference_acceleration);
    reference_velocity = ramp_velocity * r;
    reference_acceleration =
        reference_acceleration * (r * r) + ramp_velocity * ramp_clock.rate_derivative_per_s();
  };

  const auto sample_back = [&] {
    const double r = back_clock.rate();
    back.sample(back_clock.plan_time_s(), reference_deg, back_velocity, reference_acceleration);
    reference_velocity = back_velocity * r;
    reference_acceleration =
        reference_acceleration * (r * r) + back_velocity * back_clock.rate_derivative_per_s();
  };

  pacer.start();
  for (std::uint64_t k = 0;; ++k) {
    pacer.wait_for_next_tick();
    const double t_s = static_cast<double>(k) * T;
    const SensorFrame frame = parts.plant.sense();
    const PlantHealth health = parts.plant.health();

    // The operator's commands, as edges: each stop and each restart counts once.
    const std::uint32_t stops = parts.commands.stop_count();
    const std::uint32_t emergencies = parts.commands.emergency_count();
    const std::uint32_t resumes = parts.commands.resume_count();
    const bool operator_stop = stops != stops_seen;
    const bool operator_emergency = emergencies != emergencies_seen;
    const bool operator_resume = resumes != resumes_seen;
    stops_seen = stops, emergencies_seen = emergencies, resumes_seen = resumes;

    // The references at plan time, slowed by the clock's rate: θ̇*·r and θ̈*·r² + θ̇*·ṙ.
    parts.references.at(clock.plan_time_s(), cursor, reference);
    const double rate = clock.rate();
    // On the start ramp the plan has not begun: no segment yet (its limits apply all the same).
    const std::int32_t segment =
        reference.segment && !starting ? static_cast<std::int32_t>(*reference.segment) : -1;
    const Segment* current = reference.segment
                                 ? &plan.segments[*reference.segment]
                                 : (plan.segments.empty()        ? nullptr
                                    : clock.plan_time_s() <= 0.0 ? &plan.segments.front()
                                                                 : &plan.segments.back());
    const PadForces force_limit =
        current ? current->force_limit_N : uniform_pad_forces(kDefaultForceLimit_N);
    if (on_ramp && sequence.powered()) {
      sample_ramp();
    } else if (returning && sequence.powered()) {
      sample_back();
    } else if (sequence.powered()) {
      reference_deg = reference.position_deg;
      reference_velocity = reference.velocity_deg_s * rate;
      reference_acceleration = reference.acceleration_deg_s2 * (rate * rate) +
                               reference.velocity_deg_s * clock.rate_derivative_per_s();
      if (yield_on) {
        // Eq. 4: the pads' excess over the yield threshold moves the reference by Δ in posture
        // space, onto the joints along the map (ForceYield, yield_path.hpp). ∂Θ/∂ψ, for the
        // virtual work of the pads' excess and the acceleration feedforward, is taken at the
        // yielded posture ψ_plan + Δ, where the orthosis is (refreshed once that posture has
        // moved 0.5° on: it changes slowly, and costs six evaluations of the map). The arms
        // come from the last tick's nominal terms.
        const PadForces interaction = supervisor.interaction_force_N(frame);
        const PadForces magnitude = supervisor.interaction_magnitude_N(frame);
        bool needed = yield.in_episode();
        for (std::size_t p = 0; p < kPadCount; ++p)
          needed = needed || magnitude[p] > force.yield_fraction * force_limit[p];
        const PostureVector& give = yield.state().offset_deg;
        const TrunkPosture yielded_posture{reference.posture.flexion_deg + give[0],
                                           reference.posture.side_flexion_deg + give[1],
                                           reference.posture.rotation_deg + give[2]};
        if (needed &&
            (!have_jacobian || posture_distance_deg(yielded_posture, jacobian_at) > 0.5)) {
          jacobian_target = posture_jacobian(*parts.map, yielded_posture);
          jacobian_at = yielded_posture;
          if (!have_jacobian) jacobian = jacobian_target;  // Δ is still 0: nothing can jump
          have_jacobian = true;
        }
        // A refreshed Jacobian is blended in over about 0.25 s, not switched: (G' − G)·Δ would
        // otherwise step the reference at every refresh.
        jacobian += (T / 0.25) * (jacobian_target - jacobian);
        const bool was_yielding = yield.in_episode();
        yielded =
            yield.step(ForceYieldInput{interaction, magnitude, force_limit, terms.pad_torque_arm_m,
                                       jacobian, T, parts.map, reference.posture});
        reference_deg += yielded.offset_deg;
        reference_velocity += yielded.velocity_deg_s;
        reference_acceleration += yielded.acceleration_deg_s2;
        clock.set_rate_ceiling(yielded.rate_ceiling);
        result.max_yield_deg = std::max(result.max_yield_deg, yield.peak_offset_deg());
        if (yield.in_episode() && !was_yielding) {
          ++result.yield_episodes;
          parts.sink.event(
              t_s, LoopEventKind::force_yield,
              message("pad {} ({}) {:.1f} N, {:.0f} % of its {:.1f} N limit: the reference "
                      "yields (eq. 4), plan time slows",
                      yielded.worst_pad + 1, pad_name(yielded.worst_pad), yielded.worst_N,
                      100.0 * yielded.worst_share, force_limit[yielded.worst_pad]));
        } else if (was_yielding && !yield.in_episode()) {
          parts.sink.event(t_s, LoopEventKind::force_yield_end,
                           message("forces under the yield threshold and the reference back on "
                                   "the plan; the yield gave way by up to {:.1f} deg",
                                   yield.peak_offset_deg()));
        }
      }
    } else {
      // Nothing is commanded without power: the record shows the reference where the orthosis
      // is, so that a restart starts from there.
      reference_deg = frame.angle_deg;
      reference_velocity.setZero();
      reference_acceleration.setZero();
    }

    // A plant that runs its own controllers answers an older reference than this tick's: the
    // tracking error pairs each measurement with the reference it was controlled to.
    const JointVector* answered = parts.plant.answered_reference();
    const JointVector& measured_against =
        answered && sequence.powered() ? *answered : reference_deg;

    const bool powered = sequence.powered();
    const SafetyAssessment judged = supervisor.assess(
        SupervisorInput{frame, measured_against, force_limit, health, T,
                        current != nullptr ? current->speed_limit_deg_s : 0.0, last_saturated,
                        powered, yield_on ? &yielded.velocity_deg_s : nullptr,
                        answered ? nullptr : &control.duty});  // a master applies its own duty
    if (powered && sequence.state() == SupervisorState::running) {
      if (judged.action == SafetyAction::hold && !force_holding)
        parts.sink.event(t_s, LoopEventKind::force_hold, describe(judged, message.buffer()));
      if (judged.action == SafetyAction::proceed && force_holding)
        parts.sink.event(t_s, LoopEventKind::force_release, "pad forces back within limits");
      force_holding = judged.action == SafetyAction::hold;
    }
    // Held at the limit too long (docs/force.md): the movement is abandoned, the orthosis goes
    // back to neutral from the reference it was following, and the plan waits.
    if (yielded.abandon && yield_on && !returning && !on_ramp &&
        sequence.state() == SupervisorState::running) {
      const ImpedanceState& d = yield.state();
      const TrunkPosture from{reference.posture.flexion_deg + d.offset_deg[0],
                              reference.posture.side_flexion_deg + d.offset_deg[1],
                              reference.posture.rotation_deg + d.offset_deg[2]};
      const double speed_deg_s =
          force.return_speed_fraction * (current != nullptr && current->speed_limit_deg_s > 0.0
                                             ? current->speed_limit_deg_s
                                             : kDefaultSpeedLimit_deg_s);
      back.begin(*parts.map, from, reference_deg,
                 ReturnToNeutral::duration_for(from, speed_deg_s, force.min_return_s));
      back_clock = PlanClock(safety.protective_stop_s);
      back_started_s = t_s;
      returning = true;
      abandoned_segment = reference.segment ? *reference.segment : plan.segments.size() - 1;
      ++result.abandoned;
      const Segment& s = plan.segments[abandoned_segment];
      // Which repetition of its statement the segment is (a `repeat` or a warm-up writes one
      // statement many times): the report counts abandons per movement and repetition by it.
      std::size_t repetition = 1;
      std::size_t repetitions = 0;
      for (std::size_t i = 0; i < plan.segments.size(); ++i) {
        if (plan.segments[i].source != s.source) continue;
        ++repetitions;
        if (i < abandoned_segment) ++repetition;
      }
      parts.sink.event_with_details(
          t_s, LoopEventKind::movement_abandoned,
          message("segment {} (line {}, repetition {} of {}) not completed: pad {} ({}) {:.1f} N, "
                  "at least {:.0f} % of its {:.1f} N limit for {:.1f} s; yielded {:.1f} {:.1f} "
                  "{:.1f} deg; back to neutral over {:.1f} s",
                  abandoned_segment + 1, s.source.line, repetition, repetitions,
                  yielded.worst_pad + 1, pad_name(yielded.worst_pad), yielded.worst_N,
                  100.0 * force.stall_fraction, force_limit[yielded.worst_pad], yielded.held_s,
                  d.offset_deg[0], d.offset_deg[1], d.offset_deg[2], back.duration_s()),
          details("{{\"segment\": {}, \"line\": {}, \"repetition\": {}, \"repetitions\": {}, "
                  "\"pad\": {}, \"force_N\": {:.1f}, \"limit_N\": {:.1f}, \"held_s\": {:.2f}, "
                  "\"yield_deg\": [{:.2f}, {:.2f}, {:.2f}]}}",
                  abandoned_segment, s.source.line, repetition, repetitions, yielded.worst_pad + 1,
                  yielded.worst_N, force_limit[yielded.worst_pad], yielded.held_s, d.offset_deg[0],
                  d.offset_deg[1], d.offset_deg[2]));
      yield.reset();
      yielded = ForceYieldOutput{};
      clock.set_rate_ceiling(1.0);
    }
    const bool pause = parts.commands.pause_requested();
    if (sequence.state() == SupervisorState::running && pause != operator_paused)
      parts.sink.event(t_s, pause ? LoopEventKind::pause : LoopEventKind::resume,
                       pause ? "paused by the operator (category 2: held under power)"
                             : "resumed by the operator");
    operator_paused = pause;

    const SupervisorState before = sequence.state();
    const StopSequenceOutput out = sequence.step(
        StopSequenceInput{t_s, judged.action, operator_stop, operator_emergency, operator_resume,
                          on_ramp     ? ramp_clock.halted()
                          : returning ? back_clock.halted()
                                      : clock.halted(),
                          clock.plan_time_s() >= parts.references.end_s() || abandon_ends_plan,
                          on_start_path ? start_path.done(ramp_clock.plan_time_s())
                                        : restart_ramp.done(ramp_clock.plan_time_s())});

    if (out.transition) {
      const StopTransition& change = *out.transition;
      if (change.category == StopCategory::category_0) {
        result.stop_category = StopCategory::category_0;
        result.stop_decided_s = t_s;
        if (operator_emergency) {
          result.outcome = LoopOutcome::stopped;
          result.emergency = true;
          parts.sink.event(t_s, LoopEventKind::emergency_stop,
                           "emergency stop (category 0): drive cut");
        } else {
          // A link that fell silent is a fault of its own kind (its own outcome and exit status).
          const bool link =
              judged.reason == SafetyReason::plant_fault && health.fault == PlantFault::link;
          result.outcome = link ? LoopOutcome::link_lost : LoopOutcome::fault;
          result.safety = judged;
          std::array<char, 200> why{};
          const std::string_view cause = describe(judged, why);
          parts.sink.event(
              t_s, link ? LoopEventKind::link_lost : LoopEventKind::fault,
              judged.reason == SafetyReason::plant_fault && !health.detail.empty()
                  ? message("category 0 stop ({}): {}: {}", safety_reason_name(judged.reason),
                            cause, health.detail.view())
                  : message("category 0 stop ({}): {}", safety_reason_name(judged.reason), cause));
        }
      } else if (change.category == StopCategory::category_1) {
        result.stop_category = StopCategory::category_1;
        result.stop_decided_s = t_s;
        if (judged.action == SafetyAction::stop) {
          result.outcome = LoopOutcome::safety_stop;
          result.safety = judged;
          std::array<char, 200> why{};
          parts.sink.event(t_s, LoopEventKind::safety_stop,
                           message("category 1 protective stop ({}): {}; slowing to rest along "
                                   "the path within {:.2f} s",
                                   safety_reason_name(judged.reason), describe(judged, why),
                                   safety.protective_stop_s));
        } else {
          result.outcome = LoopOutcome::stopped;
          parts.sink.event(t_s, LoopEventKind::stop,
                           message("stop (category 1): slowing to rest along the path within "
                                   "{:.2f} s",
                                   safety.protective_stop_s));
        }
      } else if (change.to == SupervisorState::finished) {
        result.outcome = LoopOutcome::completed;
        parts.sink.event(t_s, LoopEventKind::complete,
                         message("therapy completed after {:.2f} s", t_s));
      } else if (change.to == SupervisorState::power_off) {
        parts.sink.event(t_s, LoopEventKind::power_off,
                         message("at rest after {:.2f} s: drive cut", t_s - result.stop_decided_s));
      } else if (change.to == SupervisorState::restarting) {
        ++result.restarts;
        parts.sink.event(
            t_s, LoopEventKind::restart,
            message("restarted by the operator: from the measured posture to the "
                    "reference over {:.1f} s{}",
                    safety.restart_ramp_s, returning ? ", then on back to neutral" : ""));
      } else if (change.to == SupervisorState::running && before == SupervisorState::restarting &&
                 !starting) {
        parts.sink.event(t_s, LoopEventKind::resume,
                         returning ? "back on the return's path: the return to neutral resumes"
                                   : "back on the reference: the plan resumes");
      }
      if (!sequence.powered()) {
        result.power_off_s = t_s;
        cut_s = 0.0;
        // A category-0 stop cuts power at once; the others arrive here at rest, under control.
        parts.plant.stop_drive(change.category == StopCategory::category_0 ? DriveStop::cut
                                                                           : DriveStop::controlled);
      }
    } else if (operator_resume && sequence.state() == SupervisorState::power_off) {
      std::array<char, 200> why{};
      parts.sink.event(t_s, LoopEventKind::restart_refused,
                       message("restart refused: {}", describe(judged, why)));
    }

    if (out.halt_now) clock.halt_now(), ramp_clock.halt_now(), back_clock.halt_now();
    if (out.decelerate) {
      clock.set_ramp_s(safety.protective_stop_s);
      clock.set_running(false);
      ramp_clock.set_running(false);
      back_clock.set_running(false);
    }
    if (out.begin_restart) {
      // From where the orthosis is, never from where the reference had got to.
      ControllerSet::reset(state);
      supervisor.restart();
      starting = false;  // a stop on the start ramp: the restart goes to the start as any other
      on_start_path = false;
      force_holding = false;
      yield.reset();
      yielded = ForceYieldOutput{};
      clock.set_rate_ceiling(1.0);
      if (returning) {
        // A stop during a return to neutral: the abandoned movement stays abandoned. The ramp
        // goes onto the return's path where its own clock halted, and the return goes on from
        // there (its clock ramps up once the ramp is done); the plan, halted at the abandon,
        // never resumes the movement the patient resisted (docs/force.md).
        JointVector back_at = JointVector::Zero();
        back.sample(back_clock.plan_time_s(), back_at, back_velocity, reference_acceleration);
        restart_ramp.begin(frame.angle_deg, back_at, safety.restart_ramp_s);
      } else {
        parts.references.at(clock.plan_time_s(), cursor, reference);
        restart_ramp.begin(frame.angle_deg, reference.position_deg, safety.restart_ramp_s);
      }
      ramp_clock = PlanClock(safety.protective_stop_s);
      on_ramp = true;
      sample_ramp();
    }
    if (out.resume_plan) {
      on_ramp = false;
      starting = false;
      on_start_path = false;
      clock.set_ramp_s(settings.ramp_s);
    }
    if (sequence.state() == SupervisorState::running)
      clock.set_running(!operator_paused && !force_holding && !returning);
    if (returning && sequence.state() == SupervisorState::running) {
      back_clock.set_running(!operator_paused);
      if (back.done(back_clock.plan_time_s()) && !abandon_ends_plan) {
        // At neutral: the plan goes on at the next segment that starts there, from rest, or
        // ends here (nothing later starts at neutral).
        const std::optional<std::size_t> next = next_from_neutral(plan, abandoned_segment);
        if (next) {
          const Segment& s = plan.segments[*next];
          parts.sink.event(t_s, LoopEventKind::returned_to_neutral,
                           message("at neutral after {:.1f} s; the plan goes on with segment {} "
                                   "(line {})",
                                   t_s - back_started_s, *next + 1, s.source.line));
          clock.restart_at(s.start_s);
          returning = false;
        } else {
          parts.sink.event(t_s, LoopEventKind::returned_to_neutral,
                           message("at neutral after {:.1f} s; no later segment starts at "
                                   "neutral: the therapy ends here",
                                   t_s - back_started_s));
          abandon_ends_plan = true;  // the reference stays at the return's end, at rest
        }
      }
    }
    // A pause holds a restart (and the start ramp) too, and so does a pad force over its limit:
    // the ramp waits under power until the supervisor releases the hold (or stops).
    if (sequence.state() == SupervisorState::restarting)
      ramp_clock.set_running(!operator_paused && judged.action != SafetyAction::hold);

    if (sequence.powered()) {
      parts.plant.follow(JointReferences{reference_deg, reference_velocity,
                                         current != nullptr && current->kind == SegmentKind::hold,
                                         operator_paused || force_holding || rate < 1.0 ||
                                             returning ||
                                             sequence.state() != SupervisorState::running});
      control_frame = frame;
      control_frame.pad_force_N = supervisor.interaction_force_N(frame);
      parts.nominal.evaluate(frame.angle_deg, control.velocity_deg_s, control_frame.pad_force_N,
                             terms);
      parts.controllers.step(state,
                             ControlInput{reference_deg, reference_velocity, reference_acceleration,
                                          frame.angle_deg, terms},
                             control);
      parts.plant.actuate(control.duty);
      last_saturated = control.saturated_count;
      if (control.saturated_count > 0) ++result.saturated_ticks;
    } else {
      control.duty.setZero();
      control.abs_term_duty = PerControlTerm{};
      last_saturated = 0;
      parts.plant.actuate(zero_duty);  // a stop reaches the motors in the tick that decides it
    }

    if (segment != last_segment && segment >= 0) {
      const Segment& s = plan.segments[static_cast<std::size_t>(segment)];
      parts.sink.event(
          t_s, LoopEventKind::segment,
          message("segment {} (line {}): {} to flexion {:.1f}, side flexion {:.1f}, rotation "
                  "{:.1f} deg in {:.1f} s",
                  segment + 1, s.source.line, s.kind == SegmentKind::hold ? "hold" : "move",
                  s.to.flexion_deg, s.to.side_flexion_deg, s.to.rotation_deg, s.duration_s));
    }
    last_segment = segment;

    const SupervisorState now = sequence.state();
    tick.t_s = t_s;
    tick.plan_time_s = clock.plan_time_s();
    tick.segment = segment;
    tick.mode = !sequence.powered() ? LoopMode::stopped
                : now == SupervisorState::restarting
                    ? (starting ? LoopMode::starting : LoopMode::restarting)
                : now != SupervisorState::running    ? LoopMode::stopping
                : returning                          ? LoopMode::returning
                : (operator_paused || force_holding) ? LoopMode::paused
                : yield.in_episode()                 ? LoopMode::yielding
                : rate < 1.0                         ? LoopMode::paused
                                                     : LoopMode::run;
    tick.hold = current != nullptr && current->kind == SegmentKind::hold && segment >= 0;
    tick.reference_deg = measured_against;
    tick.reference_velocity_deg_s = reference_velocity;
    tick.measured_deg = frame.angle_deg;
    tick.velocity_estimate_deg_s = control.velocity_deg_s;
    tick.duty = control.duty;
    tick.term_duty = control.abs_term_duty;
    tick.pad_force_N = frame.pad_force_N;
    tick.pad_shear_sensed = frame.pad_shear_sensed;
    tick.pad_shear_x_N = frame.pad_shear_x_N;
    tick.pad_shear_y_N = frame.pad_shear_y_N;
    tick.patient_valid = sequence.powered();  // τ_r formed this tick (eq. 5's data)
    // Eq. 5's data: τ_r of the full tared reading where the cells read shear (docs/force.md).
    if (tick.patient_valid)
      tick.patient_N_m =
          frame.pad_shear_sensed
              ? patient_with_shear_N_m(terms, supervisor.interaction_shear_x_N(frame),
                                       supervisor.interaction_shear_y_N(frame))
              : terms.patient_N_m;
    tick.planned = reference.posture;
    tick.yield = {yield.state().offset_deg[0], yield.state().offset_deg[1],
                  yield.state().offset_deg[2]};
    if (parts.truth != nullptr) tick.truth = parts.truth->truth();
    parts.sink.record(tick);

    parts.plant.advance(T);
    if (!starting) clock.advance(T);  // the plan clock starts once the start ramp is done
    if (on_ramp) ramp_clock.advance(T);
    if (returning) back_clock.advance(T);
    pacer.end_of_work();
    if (pacer.statistics().overruns != reported_overruns) {
      reported_overruns = pacer.statistics().overruns;
      parts.sink.event(t_s, LoopEventKind::overrun,
                       message("tick took {:.2f} ms of its {:.0f} ms",
                               1e3 * pacer.statistics().last_work_s, 1e3 * T));
    }
    if (!sequence.powered()) {
      cut_s += T;
      const double wait_s = now == SupervisorState::finished
                                ? settings.record_after_cut_s
                                : std::max(settings.record_after_cut_s, settings.await_restart_s);
      if (cut_s > wait_s) {
        result.ticks = k + 1;
        break;
      }
    }
  }
  result.duration_s = static_cast<double>(result.ticks) * T;
  result.plan_time_s = std::min(clock.plan_time_s(), parts.references.end_s());
  result.pace = pacer.summary();
  return result;
}

}  // namespace dorsa::engine
