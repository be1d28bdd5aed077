// What a physiotherapist reads of a session (docs/reports.md): the range of motion reached
// against the plan per axis and direction, each movement's repetitions done against planned and
// the range each reached, pad forces against their limits, force holds and abandoned movements,
// the supervisor's events in plain words, and decimated series for the plots. One streaming pass
// over the telemetry; memory stays flat in the session's length.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dsl/plan/pads.hpp"
#include "dsl/plan/plan.hpp"
#include "dsl/plan/posture.hpp"
#include "sessions/columns.hpp"

namespace dorsa::sessions {

class TelemetryFile;
class Session;
class MetricsAccumulator;

/// The six directions a clinician measures: flexion/extension, side flexion and rotation to the
/// left and right (positive posture angles are flexion, left side flexion and left rotation).
inline constexpr std::size_t kDirectionCount = 6;
struct DirectionRange {
  std::string name;                    ///< "flexion", "extension", "side_flexion_left", …
  std::optional<double> planned_deg;   ///< farthest the plan went this way (≥ 0), null: never
  std::optional<double> achieved_deg;  ///< farthest the trunk went, as RangeFigures::reached_by
  std::optional<double> orthosis_deg;  ///< farthest the orthosis's column went (its sensors)
};

/// What measured the range reached: the patient's own trunk (only a simulation knows it), or the
/// orthosis's column as its potentiometers read it (posture_* columns, the kinematic map's ψ of
/// the measured column joints; on the orthosis the only measure there is). The trunk lags the
/// column by the pads' and the tissue's give (docs/reports.md).
enum class ReachSource { none, trunk, orthosis };
std::string_view reach_source_name(ReachSource source);  ///< "trunk", "orthosis"; "" for none

/// Range of motion and forces from the telemetry alone (also kept in the manifest, so that
/// `dorsa progress` reads no telemetry).
struct RangeFigures {
  std::array<DirectionRange, kDirectionCount> directions;
  std::array<std::optional<double>, kPadCount> max_pad_force_N;  ///< max |pad_i|, any mode
  std::optional<double> max_force_N;                             ///< the largest of them
  bool trunk_recorded = false;                 ///< trunk_* columns present (a simulated patient)
  ReachSource reached_by = ReachSource::none;  ///< what `achieved_deg` measured
  bool reached_known() const { return reached_by != ReachSource::none; }
};

/// Accumulates RangeFigures record by record (the recorder thread calls it as it writes).
class RangeAccumulator {
 public:
  explicit RangeAccumulator(const Schema& schema);
  void add(const std::byte* record);
  RangeFigures result() const;

 private:
  const Schema* schema_;
  StandardColumnIds ids_;
  std::array<std::optional<double>, kDirectionCount> planned_, achieved_, orthosis_;
  std::array<std::optional<double>, kPadCount> pads_;
};

nlohmann::json range_json(const RangeFigures& figures);
/// Reads what range_json wrote; nullopt when `j` is not such an object.
std::optional<RangeFigures> parse_range_json(const nlohmann::json& j);

/// One excursion of the script (a movement away from neutral written once, possibly repeated).
struct MovementFigures {
  std::string label;  ///< e.g. "flexion 40° (line 4)"
  std::uint32_t line = 0;
  std::string direction;             ///< a DirectionRange name
  double planned_deg = 0.0;          ///< its target, degrees that way
  std::uint32_t planned_reps = 0;    ///< segments the plan has for it
  std::uint32_t done_reps = 0;       ///< of them, the ones the therapy got through
  std::uint32_t abandoned = 0;       ///< abandoned by the supervisor (force)
  std::vector<double> achieved_deg;  ///< per repetition, the farthest it went (as reached_by)
};

/// One trunk axis of the eq. 5 identification as the session's last stiffness_identified event
/// gave it (details written by app/session_sink.cpp): a figure, or the reason there is none.
struct IdentifiedAxis {
  std::string name;                             ///< "flexion", "side_flexion", "rotation"
  std::optional<double> stiffness_N_m_per_deg;  ///< null: not identified
  std::optional<double> damping_N_m_s_per_deg;
  std::string reason;  ///< why not, when not ("not excited: …")
};
/// The three axes of ClinicalSummary::identified_stiffness; an unknown shape reads as no figure.
std::array<IdentifiedAxis, kTrunkAxisCount> identified_axes(const nlohmann::json& stiffness);

/// A supervisor's or operator's event, in plain words.
struct ClinicalEvent {
  double t_s = 0.0;
  std::string kind;   ///< as logged
  std::string words;  ///< for a clinician
};

/// Decimated series for the plots: per bucket of records the min and max of each series, so that
/// a force peak survives however long the session.
struct PlotSeries {
  std::vector<double> t_s;
  std::array<std::vector<double>, kTrunkAxisCount> plan_deg;
  std::array<std::vector<double>, kTrunkAxisCount> reached_deg;  ///< as RangeFigures::reached_by
  std::array<std::vector<double>, kPadCount> pad_N;
  std::vector<double> force_limit_N;  ///< the lowest pad limit in force (plan), NaN unknown
};

struct ClinicalSummary {
  RangeFigures range;
  bool plan_known = false;   ///< the script was checked again; movements need it
  std::string plan_problem;  ///< why not, when not
  std::vector<MovementFigures> movements;
  std::uint32_t planned_segments = 0, reached_segments = 0;
  std::array<std::optional<double>, kPadCount> force_limit_N;  ///< lowest limit of each pad
  std::uint32_t force_holds = 0, abandoned_movements = 0;
  double force_hold_s = 0.0;
  std::vector<ClinicalEvent> events;
  nlohmann::json identified_stiffness;  ///< as the supervisor reported it; null when none
  PlotSeries series;
};

struct ClinicalOptions {
  std::size_t plot_points = 1500;  ///< buckets of the decimated series at most
  /// Fed every record too, so that a whole report (clinical figures and the engineer's
  /// metrics) reads and decompresses its telemetry once, not twice.
  MetricsAccumulator* metrics = nullptr;
};

/// `plan`: the session's script checked again (nullptr: unknown, movements are left out and
/// `plan_problem` should say why).
ClinicalSummary clinical_summary(const Session& session, const Plan* plan,
                                 const ClinicalOptions& options = {});

nlohmann::json clinical_json(const ClinicalSummary& summary);

/// The clinician's part of the text report.
std::string clinical_text(const ClinicalSummary& summary);

/// Events that abandon a movement (EventKind::movement_abandoned, the force part's abandon at the
/// limit, docs/force.md) or identify the patient's stiffness (issue 8). One place, so that the
/// reports name these kinds once.
bool abandons_movement(std::string_view kind);
bool identifies_stiffness(std::string_view kind);

/// "flexion", "side flexion to the left", …
std::string direction_words(std::string_view direction);

}  // namespace dorsa::sessions
