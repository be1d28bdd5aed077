#include "app/console/live_view.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include <fmt/format.h>

#include "dsl/plan/joints.hpp"
#include "sessions/columns.hpp"

namespace dorsa::app::console {
namespace {

std::string upper(std::string_view text) {
  std::string out(text);
  for (char& c : out)
    c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

std::string axis_label(TrunkAxis axis) {
  std::string name(axis_name(axis));
  std::replace(name.begin(), name.end(), '_', ' ');
  return name;
}

std::string posture_text(const TrunkPosture& p, const char* degree) {
  std::string out;
  for (const TrunkAxis axis : kTrunkAxes) {
    if (std::abs(p[axis]) < 0.05) continue;
    if (!out.empty()) out += ", ";
    out += fmt::format("{} {:.0f}{}", axis_label(axis), p[axis], degree);
  }
  return out.empty() ? "neutral" : out;
}

/// Events that change what the orthosis does, as opposed to progress (segments) or timing.
bool changes_state(std::string_view kind) {
  return kind != "segment" && kind != "overrun" && kind != "start";
}

}  // namespace

void LiveHistory::absorb(const LiveFrame& frame) {
  if (frame.buckets <= seen_) return;
  std::uint64_t first = seen_;
  if (frame.buckets - first > LiveFrame::kRecentBuckets) {
    missed_ += frame.buckets - LiveFrame::kRecentBuckets - first;
    first = frame.buckets - LiveFrame::kRecentBuckets;
  }
  for (std::uint64_t b = first; b < frame.buckets; ++b)
    buckets_.push_back(frame.recent[b % LiveFrame::kRecentBuckets]);
  while (buckets_.size() > kCapacity)
    buckets_.pop_front();
  seen_ = frame.buckets;
}

Level level_of(double share, double near_share) {
  return share >= 1.0 ? Level::over : share >= near_share ? Level::near : Level::ok;
}

std::string describe_segment(const Segment& segment, bool unicode) {
  const char* degree = unicode ? "\u00b0" : " deg";
  if (segment.kind == SegmentKind::hold)
    return fmt::format("hold {:.1f} s at {}", segment.duration_s,
                       posture_text(segment.from, degree));
  std::string moved;
  for (const TrunkAxis axis : kTrunkAxes) {
    if (std::abs(segment.to[axis] - segment.from[axis]) < 0.05) continue;
    if (!moved.empty()) moved += ", ";
    moved += fmt::format("{} {:.0f} {} {:.0f}{}", axis_label(axis), segment.from[axis],
                         unicode ? "\u2192" : "->", segment.to[axis], degree);
  }
  if (moved.empty()) moved = "to " + posture_text(segment.to, degree);
  return fmt::format("{}, {:.1f} s", moved, segment.duration_s);
}

std::pair<int, int> repetition_of(const Plan& plan, std::size_t index) {
  int repetition = 0, repetitions = 0;
  const SourceLocation& where = plan.segments[index].source;
  for (std::size_t i = 0; i < plan.segments.size(); ++i) {
    if (!(plan.segments[i].source == where)) continue;
    ++repetitions;
    if (i <= index) ++repetition;
  }
  return {repetition, repetitions};
}

LiveView live_view(const LiveFrame& frame, const Plan& plan, const engine::SafetySettings& safety,
                   const std::deque<LiveEvent>& events, bool finished, bool unicode,
                   std::size_t max_events) {
  LiveView view;
  view.started = frame.ticks > 0;
  view.finished = finished;
  view.duration_s = plan.duration_s();
  view.segments = static_cast<int>(plan.segments.size());
  const engine::TickTelemetry& tick = frame.tick;

  view.state =
      view.started ? upper(sessions::mode_name(static_cast<std::int32_t>(tick.mode))) : "STARTING";
  for (auto e = events.rbegin(); e != events.rend(); ++e) {
    const std::string_view kind = event_name(e->kind);
    if (!changes_state(kind)) continue;
    view.reason = std::string(e->message());
    if (kind == "complete") view.state = finished ? "COMPLETED" : view.state;
    break;
  }
  // Completed at rest is the good ending; any other standstill or slowing is worth a look.
  const bool completed = view.state == "COMPLETED";
  view.state_level = tick.mode == engine::LoopMode::run || completed || !view.started ? Level::ok
                     : tick.mode == engine::LoopMode::stopped                         ? Level::over
                                                                                      : Level::near;
  // A stop that is not a completion is red even before the drive is cut.
  for (const LiveEvent& e : events) {
    const std::string_view kind = event_name(e.kind);
    if (kind == "emergency_stop" || kind == "safety_stop" || kind == "fault")
      view.state_level = Level::over;
  }

  view.elapsed_s = tick.t_s;
  view.plan_time_s = std::clamp(tick.plan_time_s, 0.0, view.duration_s);
  view.time_left_s = view.duration_s - view.plan_time_s;
  const Segment* segment = nullptr;
  if (tick.segment >= 0 && static_cast<std::size_t>(tick.segment) < plan.segments.size()) {
    segment = &plan.segments[static_cast<std::size_t>(tick.segment)];
    view.segment = tick.segment + 1;
    view.movement = describe_segment(*segment, unicode);
    std::tie(view.repetition, view.repetitions) =
        repetition_of(plan, static_cast<std::size_t>(tick.segment));
  } else {
    view.movement = view.started && tick.plan_time_s > 0.0 ? "at rest" : "before the first move";
  }

  const double near = safety.force_resume_fraction;
  view.joints.reserve(kJointCount);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    JointRow row;
    row.name = std::string(kJointNames[j]);
    row.reference_deg = tick.reference_deg[j];
    row.measured_deg = tick.measured_deg[j];
    row.error_deg = row.measured_deg - row.reference_deg;
    row.error_share = safety.max_tracking_error_deg > 0.0
                          ? std::abs(row.error_deg) / safety.max_tracking_error_deg
                          : 0.0;
    row.level = level_of(row.error_share, near);
    view.joints.push_back(std::move(row));
  }
  for (const TrunkAxis axis : kTrunkAxes) {
    AxisRow& row = view.axes[static_cast<std::size_t>(axis)];
    row.name = axis_label(axis);
    row.plan_deg = tick.planned[axis];
    if (tick.has_truth) row.actual_deg = tick.truth.trunk[axis];
  }
  for (std::size_t p = 0; p < kPadCount; ++p) {
    PadRow& row = view.pads[p];
    row.name = std::string(pad_name(p));
    std::replace(row.name.begin(), row.name.end(), '_', ' ');
    row.force_N = std::abs(tick.pad_force_N[p]);
    row.limit_N = segment                 ? segment->force_limit_N[p]
                  : plan.segments.empty() ? 0.0
                                          : plan.segments.front().force_limit_N[p];
    // Against the force that pauses the movement (the supervisor's hold threshold).
    const double hold_N = row.limit_N * safety.force_hold_fraction;
    row.share = hold_N > 0.0 ? row.force_N / hold_N : 0.0;
    row.level = level_of(row.share, near);
  }
  view.eq31 = frame.eq31;
  view.max_error_deg = frame.max_error_deg;
  if (frame.max_error_joint >= 0)
    view.max_error_joint =
        std::string(kJointNames[static_cast<std::size_t>(frame.max_error_joint)]);

  const std::size_t first = events.size() > max_events ? events.size() - max_events : 0;
  for (std::size_t i = first; i < events.size(); ++i)
    view.events.push_back(
        {events[i].t_s, std::string(event_name(events[i].kind)), std::string(events[i].message())});
  return view;
}

}  // namespace dorsa::app::console
