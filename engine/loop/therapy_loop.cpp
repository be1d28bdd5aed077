#include "engine/loop/therapy_loop.hpp"

#include <algorithm>
#include <array>
#include <span>

#include <fmt/format.h>

#include "engine/loop/plan_clock.hpp"
#include "engine/safety/restart_ramp.hpp"
#include "engine/safety/stop_sequence.hpp"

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
  std::array<char, 200> buffer_{};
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
  supervisor.set_planned_joint_speeds(planned_peak_speeds(parts.references, T));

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
  }

  JointVector ramp_velocity = JointVector::Zero();
  const auto sample_ramp = [&] {
    const double r = ramp_clock.rate();
    restart_ramp.sample(ramp_clock.plan_time_s(), reference_deg, ramp_velocity,
                        reference_acceleration);
    reference_velocity = ramp_velocity * r;
    reference_acceleration =
        reference_acceleration * (r * r) + ramp_velocity * ramp_clock.rate_derivative_per_s();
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
    const std::int32_t segment =
        reference.segment ? static_cast<std::int32_t>(*reference.segment) : -1;
    const Segment* current = reference.segment
                                 ? &plan.segments[*reference.segment]
                                 : (plan.segments.empty()        ? nullptr
                                    : clock.plan_time_s() <= 0.0 ? &plan.segments.front()
                                                                 : &plan.segments.back());
    const PadForces force_limit =
        current ? current->force_limit_N : uniform_pad_forces(kDefaultForceLimit_N);
    if (on_ramp && sequence.powered()) {
      sample_ramp();
    } else if (sequence.powered()) {
      reference_deg = reference.position_deg;
      reference_velocity = reference.velocity_deg_s * rate;
      reference_acceleration = reference.acceleration_deg_s2 * (rate * rate) +
                               reference.velocity_deg_s * clock.rate_derivative_per_s();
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
    const SafetyAssessment judged = supervisor.assess(SupervisorInput{
        frame, measured_against, force_limit, health, T,
        current != nullptr ? current->speed_limit_deg_s : 0.0, last_saturated, powered});
    if (powered && sequence.state() == SupervisorState::running) {
      if (judged.action == SafetyAction::hold && !force_holding)
        parts.sink.event(t_s, LoopEventKind::force_hold, describe(judged, message.buffer()));
      if (judged.action == SafetyAction::proceed && force_holding)
        parts.sink.event(t_s, LoopEventKind::force_release, "pad forces back within limits");
      force_holding = judged.action == SafetyAction::hold;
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
                          on_ramp ? ramp_clock.halted() : clock.halted(),
                          clock.plan_time_s() >= parts.references.end_s(),
                          restart_ramp.done(ramp_clock.plan_time_s())});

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
        parts.sink.event(t_s, LoopEventKind::restart,
                         message("restarted by the operator: from the measured posture to the "
                                 "reference over {:.1f} s",
                                 safety.restart_ramp_s));
      } else if (change.to == SupervisorState::running && before == SupervisorState::restarting) {
        parts.sink.event(t_s, LoopEventKind::resume, "back on the reference: the plan resumes");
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

    if (out.halt_now) clock.halt_now(), ramp_clock.halt_now();
    if (out.decelerate) {
      clock.set_ramp_s(safety.protective_stop_s);
      clock.set_running(false);
      ramp_clock.set_running(false);
    }
    if (out.begin_restart) {
      // From where the orthosis is, never from where the reference had got to.
      ControllerSet::reset(state);
      supervisor.restart();
      force_holding = false;
      parts.references.at(clock.plan_time_s(), cursor, reference);
      restart_ramp.begin(frame.angle_deg, reference.position_deg, safety.restart_ramp_s);
      ramp_clock = PlanClock(safety.protective_stop_s);
      on_ramp = true;
      sample_ramp();
    }
    if (out.resume_plan) {
      on_ramp = false;
      clock.set_ramp_s(settings.ramp_s);
    }
    if (sequence.state() == SupervisorState::running)
      clock.set_running(!operator_paused && !force_holding);
    if (sequence.state() == SupervisorState::restarting)  // a pause holds a restart too
      ramp_clock.set_running(!operator_paused);

    if (sequence.powered()) {
      parts.plant.follow(JointReferences{reference_deg, reference_velocity,
                                         current != nullptr && current->kind == SegmentKind::hold,
                                         operator_paused || force_holding || rate < 1.0 ||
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
    tick.mode = !sequence.powered()                                ? LoopMode::stopped
                : now == SupervisorState::restarting               ? LoopMode::restarting
                : now != SupervisorState::running                  ? LoopMode::stopping
                : (operator_paused || force_holding || rate < 1.0) ? LoopMode::paused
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
    if (tick.patient_valid) tick.patient_N_m = terms.patient_N_m;
    tick.planned = reference.posture;
    if (parts.truth != nullptr) tick.truth = parts.truth->truth();
    parts.sink.record(tick);

    parts.plant.advance(T);
    clock.advance(T);
    if (on_ramp) ramp_clock.advance(T);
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
