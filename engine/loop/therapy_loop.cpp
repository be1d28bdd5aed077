#include "engine/loop/therapy_loop.hpp"

#include <algorithm>
#include <array>
#include <span>

#include <fmt/format.h>

#include "engine/loop/plan_clock.hpp"

namespace dorsa::engine {
namespace {

/// The loop's phases: following the plan (perhaps paused), slowing to a controlled stop, and
/// with the drive cut (after the end, a stop or a fault) while the record shows the rest.
enum class Phase : std::uint8_t { running, stopping, cut };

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

LoopResult run_therapy(const LoopParts& parts, const LoopSettings& settings) {
  const double T = parts.controllers.sample_s();
  const Plan& plan = parts.plan;
  PlanClock clock(settings.ramp_s);
  Pacer pacer(T, settings.realtime);
  Message message;

  // Everything the tick touches is made here, before the first tick.
  ControllerState state;
  ControlOutput control;
  NominalTerms terms;
  ReferenceSample reference;
  ReferenceCursor cursor;
  JointVector reference_velocity = JointVector::Zero();
  JointVector reference_acceleration = JointVector::Zero();
  const JointVector zero_duty = JointVector::Zero();
  TickTelemetry tick;
  tick.has_truth = parts.truth != nullptr;

  LoopResult result;
  Phase phase = Phase::running;
  double halted_s = 0.0;
  double cut_s = 0.0;
  bool force_holding = false;
  bool operator_paused = false;
  std::int32_t last_segment = -2;
  std::uint64_t reported_overruns = 0;

  const auto cut_drive = [&](LoopOutcome outcome, double t_s, LoopEventKind kind,
                             std::string_view why, DriveStop how = DriveStop::cut) {
    phase = Phase::cut;
    result.outcome = outcome;
    parts.plant.actuate(zero_duty);  // a stop reaches the motors in the tick that decides it
    parts.plant.stop_drive(how);
    parts.sink.event(t_s, kind, why);
  };

  parts.sink.event(0.0, LoopEventKind::start,
                   message("{} segments, {:.1f} s, T = {} s, {}", plan.segments.size(),
                           parts.references.duration_s(), T,
                           settings.realtime ? "real time" : "as fast as possible"));
  pacer.start();
  for (std::uint64_t k = 0;; ++k) {
    pacer.wait_for_next_tick();
    const double t_s = static_cast<double>(k) * T;
    const SensorFrame frame = parts.plant.sense();
    const PlantHealth health = parts.plant.health();

    // The emergency stop comes before anything else.
    if (phase != Phase::cut && parts.commands.emergency_stop_requested()) {
      result.emergency = true;
      cut_drive(LoopOutcome::stopped, t_s, LoopEventKind::emergency_stop,
                "emergency stop: drive cut");
    }

    // The references at plan time, slowed by the clock's rate: θ̇*·r and θ̈*·r² + θ̇*·ṙ.
    parts.references.at(clock.plan_time_s(), cursor, reference);
    const double rate = clock.rate();
    reference_velocity = reference.velocity_deg_s * rate;
    reference_acceleration = reference.acceleration_deg_s2 * (rate * rate) +
                             reference.velocity_deg_s * clock.rate_derivative_per_s();
    const std::int32_t segment =
        reference.segment ? static_cast<std::int32_t>(*reference.segment) : -1;
    const Segment* current = reference.segment
                                 ? &plan.segments[*reference.segment]
                                 : (plan.segments.empty()        ? nullptr
                                    : clock.plan_time_s() <= 0.0 ? &plan.segments.front()
                                                                 : &plan.segments.back());
    const PadForces force_limit =
        current ? current->force_limit_N : uniform_pad_forces(kDefaultForceLimit_N);

    // A plant that runs its own controllers answers an older reference than this tick's.
    const JointVector* answered = parts.plant.answered_reference();
    const JointVector& measured_against = answered ? *answered : reference.position_deg;

    if (phase != Phase::cut) {
      const SafetyAssessment judged =
          parts.supervisor.assess(frame, measured_against, force_limit, health, T);
      switch (judged.action) {
        case SafetyAction::fault: {
          result.safety = judged;
          // The plant's own account of its fault (PlantHealth::detail) belongs in the event log.
          std::array<char, 160> reason{};
          const std::string_view why = describe(judged, reason);
          const bool link =
              judged.reason == SafetyReason::plant_fault && health.fault == PlantFault::link;
          cut_drive(link ? LoopOutcome::link_lost : LoopOutcome::fault, t_s,
                    link ? LoopEventKind::link_lost : LoopEventKind::fault,
                    judged.reason == SafetyReason::plant_fault && !health.detail.empty()
                        ? message("{}: {}", why, health.detail.view())
                        : message("{}", why));
          break;
        }
        case SafetyAction::stop:
          result.safety = judged;
          cut_drive(LoopOutcome::safety_stop, t_s, LoopEventKind::safety_stop,
                    describe(judged, message.buffer()));
          break;
        case SafetyAction::hold:
          if (!force_holding)
            parts.sink.event(t_s, LoopEventKind::force_hold, describe(judged, message.buffer()));
          force_holding = true;
          break;
        case SafetyAction::proceed:
          if (force_holding)
            parts.sink.event(t_s, LoopEventKind::force_release, "pad forces back within limits");
          force_holding = false;
          break;
      }
    }

    if (phase == Phase::running) {
      if (parts.commands.stop_requested()) {
        phase = Phase::stopping;
        result.outcome = LoopOutcome::stopped;
        parts.sink.event(t_s, LoopEventKind::stop, "stop: slowing to rest along the path");
      } else {
        const bool pause = parts.commands.pause_requested();
        if (pause != operator_paused)
          parts.sink.event(t_s, pause ? LoopEventKind::pause : LoopEventKind::resume,
                           pause ? "paused by the operator" : "resumed by the operator");
        operator_paused = pause;
        clock.set_running(!operator_paused && !force_holding);
        if (clock.plan_time_s() >= parts.references.end_s())
          cut_drive(LoopOutcome::completed, t_s, LoopEventKind::complete,
                    message("therapy completed after {:.2f} s", t_s), DriveStop::controlled);
      }
    }
    if (phase == Phase::stopping) {
      clock.set_running(false);
      if (clock.halted() && (halted_s += T) >= settings.hold_before_cut_s)
        cut_drive(result.outcome, t_s, LoopEventKind::stop, "at rest: drive cut",
                  DriveStop::controlled);
    }

    if (phase != Phase::cut) {
      parts.plant.follow(JointReferences{reference.position_deg, reference_velocity,
                                         current != nullptr && current->kind == SegmentKind::hold,
                                         operator_paused || force_holding || rate < 1.0});
      parts.nominal.evaluate(frame.angle_deg, control.velocity_deg_s, frame.pad_force_N, terms);
      parts.controllers.step(state,
                             ControlInput{reference.position_deg, reference_velocity,
                                          reference_acceleration, frame.angle_deg, terms},
                             control);
      parts.plant.actuate(control.duty);
      if (control.saturated_count > 0) ++result.saturated_ticks;
    } else {
      control.duty.setZero();
      control.abs_term_duty = PerControlTerm{};
      parts.plant.actuate(zero_duty);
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

    tick.t_s = t_s;
    tick.plan_time_s = clock.plan_time_s();
    tick.segment = segment;
    tick.mode = phase == Phase::cut                                ? LoopMode::stopped
                : phase == Phase::stopping                         ? LoopMode::stopping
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
    tick.planned = reference.posture;
    if (parts.truth != nullptr) tick.truth = parts.truth->truth();
    parts.sink.record(tick);

    parts.plant.advance(T);
    clock.advance(T);
    pacer.end_of_work();
    if (pacer.statistics().overruns != reported_overruns) {
      reported_overruns = pacer.statistics().overruns;
      parts.sink.event(t_s, LoopEventKind::overrun,
                       message("tick took {:.2f} ms of its {:.0f} ms",
                               1e3 * pacer.statistics().last_work_s, 1e3 * T));
    }
    if (phase == Phase::cut && (cut_s += T) > settings.record_after_cut_s) {
      result.ticks = k + 1;
      break;
    }
  }
  result.duration_s = static_cast<double>(result.ticks) * T;
  result.plan_time_s = std::min(clock.plan_time_s(), parts.references.end_s());
  result.pace = pacer.summary();
  return result;
}

}  // namespace dorsa::engine
