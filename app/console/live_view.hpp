// What the live-session screen shows, worked out from the latest snapshot: no drawing here, so
// that tests read what an operator would see. Generic over the loop's modes and event kinds:
// their names come from the engine and the session format, so a new state shows as it is named.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "app/console/live_sink.hpp"
#include "dsl/plan/plan.hpp"
#include "engine/safety/safety_supervisor.hpp"

namespace dorsa::app::console {

/// How close a value is to its limit, for colour (or emphasis on a monochrome terminal).
enum class Level : std::uint8_t { ok, near, over };

/// The scrolling plots' data: one peak bucket per 0.1 s, the latest `kCapacity`.
class LiveHistory {
 public:
  static constexpr std::size_t kCapacity = 3000;  ///< 5 minutes, wider than any terminal
  /// Takes the frame's buckets not taken yet (older ones than its ring holds are gone).
  void absorb(const LiveFrame& frame);
  const std::deque<PeakBucket>& buckets() const { return buckets_; }
  std::uint64_t missed() const { return missed_; }  ///< buckets the reader was too slow for

 private:
  std::deque<PeakBucket> buckets_;
  std::uint64_t seen_ = 0;
  std::uint64_t missed_ = 0;
};

struct JointRow {
  std::string name;
  double reference_deg = 0.0, measured_deg = 0.0, error_deg = 0.0;
  double error_share = 0.0;  ///< |error| of the supervisor's tracking limit (0…1+)
  Level level = Level::ok;
};

struct AxisRow {
  std::string name;  ///< "flexion", "side flexion", "rotation"
  double plan_deg = 0.0;
  std::optional<double> actual_deg;  ///< the trunk itself (simulation only)
};

struct PadRow {
  std::string name;
  double force_N = 0.0;  ///< magnitude, as the supervisor judges it
  double limit_N = 0.0;  ///< the current segment's admissible force
  double share = 0.0;    ///< force / limit
  Level level = Level::ok;
};

struct EventLine {
  double t_s = 0.0;
  std::string kind;
  std::string message;
};

struct LiveView {
  bool started = false;   ///< a tick has come
  bool finished = false;  ///< the loop has returned
  std::string state;      ///< the loop's mode in capitals: RUN, PAUSED, STOPPING, STOPPED, …
  std::string reason;     ///< the latest event that changed the state, e.g. a force hold
  Level state_level = Level::ok;
  std::string movement;  ///< "flexion 0 → 40°, 16.0 s" / "hold 3.0 s at flexion 40°"
  int repetition = 0, repetitions = 0;  ///< of the statement the segment was written as
  int segment = 0, segments = 0;        ///< 1-based
  double elapsed_s = 0.0, plan_time_s = 0.0, time_left_s = 0.0, duration_s = 0.0;
  std::vector<JointRow> joints;
  std::array<AxisRow, kTrunkAxisCount> axes;
  std::array<PadRow, kPadCount> pads;
  double eq31 = 0.0;  ///< this tick's, deg² + (deg/s)²
  double max_error_deg = 0.0;
  std::string max_error_joint;
  std::vector<EventLine> events;  ///< the latest, newest last
};

/// `events`: the loop's events so far (the view takes the newest `max_events`). `unicode`
/// picks the arrow and degree glyphs of the movement line.
LiveView live_view(const LiveFrame& frame, const Plan& plan, const engine::SafetySettings& safety,
                   const std::deque<LiveEvent>& events, bool finished, bool unicode,
                   std::size_t max_events = 8);

/// "flexion 0 → 40°, 16.0 s" for a movement, "hold 3.0 s at neutral" for a hold.
std::string describe_segment(const Segment& segment, bool unicode);

/// Which repetition of its statement segment `index` is, and how many there are.
std::pair<int, int> repetition_of(const Plan& plan, std::size_t index);

/// The share at which a pad or joint counts as near its limit: the supervisor's resume
/// threshold (forces come back below it before a hold ends).
Level level_of(double share, double near_share);

}  // namespace dorsa::app::console
