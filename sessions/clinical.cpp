#include "sessions/clinical.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>

#include <fmt/format.h>

#include "dsl/plan/event_kind.hpp"
#include "sessions/metrics.hpp"
#include "sessions/report_keys.hpp"
#include "sessions/session_reader.hpp"

namespace dorsa::sessions {

using nlohmann::json;

namespace {

constexpr std::array<std::string_view, kDirectionCount> kDirectionNames{
    "flexion",       "extension",     "side_flexion_left", "side_flexion_right",
    "rotation_left", "rotation_right"};

/// Direction index of a signed angle on an axis: even = positive (flexion, left), odd = negative.
std::size_t direction_index(std::size_t axis, bool positive) {
  return 2 * axis + (positive ? 0 : 1);
}

void raise(std::optional<double>& best, double value) {
  if (std::isfinite(value) && (!best || value > *best)) best = value;
}

json opt(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}

std::optional<double> read_opt(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? std::optional<double>{j[key].get<double>()}
                                               : std::nullopt;
}

std::string string_of(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : "";
}

std::string fixed(const std::optional<double>& v, int decimals, std::string_view unit = "") {
  if (!v) return "n/a";
  return fmt::format("{:.{}f}{}", *v, decimals, unit);
}

/// How a clinician reads an event kind: `words`, then the event's own message after ": " when
/// `with_message`; empty words for the loop's bookkeeping, which says nothing to a clinician.
struct ClinicalWording {
  EventKind kind;
  std::string_view words;
  bool with_message;
};

/// Kinds without a row here (new ones) read as the meaning kEventKinds gives them.
constexpr std::array kClinicalWording{
    ClinicalWording{EventKind::start, "", false},
    ClinicalWording{EventKind::segment, "", false},
    ClinicalWording{EventKind::overrun, "", false},
    ClinicalWording{EventKind::complete, "", false},
    ClinicalWording{EventKind::session_end, "", false},
    ClinicalWording{EventKind::force_hold, "Paused: a pad pressed harder than its limit", true},
    ClinicalWording{EventKind::force_release, "Resumed: pad forces back within their limits",
                    false},
    ClinicalWording{EventKind::pause, "Paused by the therapist", false},
    ClinicalWording{EventKind::resume, "Resumed by the therapist", false},
    ClinicalWording{EventKind::stop, "Stopped by the therapist: the orthosis slowed to rest",
                    false},
    ClinicalWording{EventKind::emergency_stop, "Emergency stop: the drive was cut at once", false},
    ClinicalWording{EventKind::safety_stop, "Stopped by the safety supervisor", true},
    ClinicalWording{EventKind::fault, "Stopped by a fault of the orthosis", true},
    ClinicalWording{EventKind::link_lost, "Stopped: the link to the orthosis was lost", true},
    ClinicalWording{EventKind::hangup,
                    "Stopped: the console's screen was closed, and the orthosis slowed to rest",
                    false},
    ClinicalWording{EventKind::interrupted,
                    "The session was cut off (dorsa ended without closing it)", false},
    ClinicalWording{EventKind::start_ramp,
                    "Before the first movement the orthosis was brought gently from where it "
                    "stood to the therapy's start",
                    false},
    ClinicalWording{EventKind::start_refused,
                    "Not started: the orthosis stood too far from the therapy's start", true},
    ClinicalWording{EventKind::records_dropped,
                    "Some telemetry was not recorded (the disk fell behind)", false},
};

/// The event's words for a clinician; nullopt for bookkeeping. Kinds this dorsa does not know
/// (a newer writer's) keep their own message.
std::optional<std::string> plain_words(const std::string& kind, const std::string& message) {
  const std::optional<EventKind> known = parse_event_kind(kind);
  if (!known) return message.empty() ? kind : message;
  const auto with = [&](std::string_view words) {
    return message.empty() ? std::string{words} : fmt::format("{}: {}", words, message);
  };
  for (const ClinicalWording& w : kClinicalWording)
    if (w.kind == *known) {
      if (w.words.empty()) return std::nullopt;
      return w.with_message ? with(w.words) : std::string{w.words};
    }
  std::string meaning;
  for (const EventKindInfo& info : kEventKinds)
    if (info.value == *known) meaning = std::string{info.meaning};
  if (!meaning.empty()) meaning[0] = static_cast<char>(std::toupper(meaning[0]));
  return with(meaning);
}

/// The one axis a movement is about: the one that changes most.
std::size_t main_axis(const Segment& s) {
  std::size_t best = 0;
  double most = -1.0;
  for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
    const double change = std::abs(s.to[kTrunkAxes[a]] - s.from[kTrunkAxes[a]]);
    if (change > most) {
      most = change;
      best = a;
    }
  }
  return best;
}

/// Buckets of records reduced to their min and max, halved whenever there are too many.
class Decimator {
 public:
  static constexpr std::size_t kSeries = 2 * kTrunkAxisCount + kPadCount + 1;

  explicit Decimator(std::size_t max_buckets) : max_(std::max<std::size_t>(max_buckets, 16)) {}

  void add(double t, const std::array<double, kSeries>& values) {
    if (open_ && open_count_ >= per_bucket_) close();
    if (!open_) {
      current_ = Bucket{t, t, values, values};
      open_ = true;
      open_count_ = 0;
    }
    current_.t_last = t;
    for (std::size_t i = 0; i < kSeries; ++i) {
      if (!std::isfinite(values[i])) continue;
      if (!std::isfinite(current_.low[i]) || values[i] < current_.low[i])
        current_.low[i] = values[i];
      if (!std::isfinite(current_.high[i]) || values[i] > current_.high[i])
        current_.high[i] = values[i];
    }
    ++open_count_;
  }

  PlotSeries finish() {
    if (open_) close();
    PlotSeries out;
    const auto push = [&](double t, const std::array<double, kSeries>& v) {
      out.t_s.push_back(t);
      for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
        out.plan_deg[a].push_back(v[a]);
        out.reached_deg[a].push_back(v[kTrunkAxisCount + a]);
      }
      for (std::size_t p = 0; p < kPadCount; ++p)
        out.pad_N[p].push_back(v[2 * kTrunkAxisCount + p]);
      out.force_limit_N.push_back(v[kSeries - 1]);
    };
    for (const Bucket& b : buckets_) {
      push(b.t_first, b.low);
      if (b.t_last > b.t_first) push(b.t_last, b.high);
    }
    return out;
  }

 private:
  struct Bucket {
    double t_first, t_last;
    std::array<double, kSeries> low, high;
  };
  void close() {
    buckets_.push_back(current_);
    open_ = false;
    if (buckets_.size() >= max_) {
      // Merge pairs: the series keeps its extremes, at half the resolution.
      std::vector<Bucket> merged;
      for (std::size_t i = 0; i + 1 < buckets_.size(); i += 2) {
        Bucket m = buckets_[i];
        const Bucket& n = buckets_[i + 1];
        m.t_last = n.t_last;
        for (std::size_t k = 0; k < kSeries; ++k) {
          m.low[k] = std::fmin(m.low[k], n.low[k]);
          m.high[k] = std::fmax(m.high[k], n.high[k]);
        }
        merged.push_back(m);
      }
      if (buckets_.size() % 2 == 1) merged.push_back(buckets_.back());
      buckets_ = std::move(merged);
      per_bucket_ *= 2;
    }
  }

  std::size_t max_;
  std::size_t per_bucket_ = 1;
  std::vector<Bucket> buckets_;
  Bucket current_{};
  bool open_ = false;
  std::size_t open_count_ = 0;
};

}  // namespace

bool abandons_movement(std::string_view kind) {
  return kind == event_name(EventKind::movement_abandoned);
}

bool identifies_stiffness(std::string_view kind) {
  return kind == event_name(EventKind::stiffness_identified);
}

std::array<IdentifiedAxis, kTrunkAxisCount> identified_axes(const json& k) {
  // The event's details: per axis a number or null in N·m/deg, the damping per axis, and the
  // reason beside a null.
  const auto number = [](const json& in, const std::string& name) -> std::optional<double> {
    if (in.is_object() && in.contains(name) && in[name].is_number()) return in[name].get<double>();
    return std::nullopt;
  };
  const json none = json::object();
  const json& damping = k.is_object() ? k.value("damping_N_m_s_per_deg", none) : none;
  const json& reasons = k.is_object() ? k.value("reasons", none) : none;
  std::array<IdentifiedAxis, kTrunkAxisCount> out;
  for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
    IdentifiedAxis& axis = out[a];
    axis.name = std::string{axis_name(kTrunkAxes[a])};
    axis.stiffness_N_m_per_deg = number(k, axis.name);
    axis.damping_N_m_s_per_deg = number(damping, axis.name);
    if (!axis.stiffness_N_m_per_deg)
      axis.reason =
          reasons.is_object() && reasons.contains(axis.name) && reasons[axis.name].is_string()
              ? reasons[axis.name].get<std::string>()
              : "no figure";
  }
  return out;
}

std::string_view reach_source_name(ReachSource source) {
  switch (source) {
    case ReachSource::trunk:
      return "trunk";
    case ReachSource::orthosis:
      return "orthosis";
    case ReachSource::none:
      break;
  }
  return "";
}

std::string direction_words(std::string_view direction) {
  if (direction == "flexion") return "flexion";
  if (direction == "extension") return "extension";
  if (direction == "side_flexion_left") return "side flexion to the left";
  if (direction == "side_flexion_right") return "side flexion to the right";
  if (direction == "rotation_left") return "rotation to the left";
  if (direction == "rotation_right") return "rotation to the right";
  return std::string{direction};
}

RangeAccumulator::RangeAccumulator(const Schema& schema)
    : schema_(&schema), ids_(StandardColumnIds::resolve(schema)) {}

void RangeAccumulator::add(const std::byte* record) {
  for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
    if (ids_.plan_deg[a]) {
      const double v = read_value(*schema_, record, *ids_.plan_deg[a]);
      raise(planned_[direction_index(a, v >= 0.0)], std::abs(v));
    }
    if (ids_.trunk_deg[a]) {
      const double v = read_value(*schema_, record, *ids_.trunk_deg[a]);
      raise(achieved_[direction_index(a, v >= 0.0)], std::abs(v));
    }
    if (ids_.posture_deg[a]) {
      const double v = read_value(*schema_, record, *ids_.posture_deg[a]);
      if (std::isfinite(v)) raise(orthosis_[direction_index(a, v >= 0.0)], std::abs(v));
    }
  }
  for (std::size_t p = 0; p < kPadCount; ++p)
    if (ids_.pad_N[p]) raise(pads_[p], std::abs(read_value(*schema_, record, *ids_.pad_N[p])));
}

RangeFigures RangeAccumulator::result() const {
  RangeFigures r;
  const auto any = [](const auto& ids) {
    return std::any_of(ids.begin(), ids.end(), [](const auto& id) { return id.has_value(); });
  };
  r.trunk_recorded = any(ids_.trunk_deg);
  // The trunk itself where the plant knows it; else the orthosis's measured column.
  r.reached_by = r.trunk_recorded        ? ReachSource::trunk
                 : any(ids_.posture_deg) ? ReachSource::orthosis
                                         : ReachSource::none;
  for (std::size_t d = 0; d < kDirectionCount; ++d) {
    r.directions[d].name = std::string{kDirectionNames[d]};
    r.directions[d].planned_deg = planned_[d];
    r.directions[d].achieved_deg =
        r.reached_by == ReachSource::orthosis ? orthosis_[d] : achieved_[d];
    r.directions[d].orthosis_deg = orthosis_[d];
  }
  r.max_pad_force_N = pads_;
  for (const auto& p : pads_)
    if (p) raise(r.max_force_N, *p);
  return r;
}

json range_json(const RangeFigures& f) {
  json directions = json::object();
  for (const DirectionRange& d : f.directions)
    directions[d.name] = {{"planned_deg", opt(d.planned_deg)},
                          {"achieved_deg", opt(d.achieved_deg)},
                          {"orthosis_deg", opt(d.orthosis_deg)}};
  json pads = json::array();
  for (const auto& p : f.max_pad_force_N)
    pads.push_back(opt(p));
  return json{{key::range_of_motion, directions},
              {key::trunk_recorded, f.trunk_recorded},
              {key::reached_by, f.reached_known() ? json(reach_source_name(f.reached_by)) : json()},
              {key::max_pad_force_N, pads},
              {key::max_force_N, opt(f.max_force_N)}};
}

std::optional<RangeFigures> parse_range_json(const json& j) {
  if (!j.is_object() || !j.contains(key::range_of_motion) || !j[key::range_of_motion].is_object())
    return std::nullopt;
  RangeFigures f;
  for (std::size_t d = 0; d < kDirectionCount; ++d) {
    f.directions[d].name = std::string{kDirectionNames[d]};
    const json& r = j[key::range_of_motion].value(f.directions[d].name, json::object());
    f.directions[d].planned_deg = read_opt(r, "planned_deg");
    f.directions[d].achieved_deg = read_opt(r, "achieved_deg");
    f.directions[d].orthosis_deg = read_opt(r, "orthosis_deg");
  }
  f.trunk_recorded = j.value(std::string{key::trunk_recorded}, false);
  // Sessions recorded before reached_by was written reached by the trunk or not at all.
  const json& by = j.value(std::string{key::reached_by}, json());
  const std::string by_name = by.is_string() ? by.get<std::string>() : "";
  f.reached_by = by_name == reach_source_name(ReachSource::orthosis) ? ReachSource::orthosis
                 : by_name == reach_source_name(ReachSource::trunk) || f.trunk_recorded
                     ? ReachSource::trunk
                     : ReachSource::none;
  if (j.contains("max_pad_force_N") && j["max_pad_force_N"].is_array())
    for (std::size_t p = 0; p < kPadCount && p < j["max_pad_force_N"].size(); ++p)
      if (j["max_pad_force_N"][p].is_number()) f.max_pad_force_N[p] = j["max_pad_force_N"][p];
  f.max_force_N = read_opt(j, "max_force_N");
  return f;
}

ClinicalSummary clinical_summary(const Session& session, const Plan* plan,
                                 const ClinicalOptions& options) {
  ClinicalSummary out;
  const TelemetryFile& telemetry = session.telemetry();
  const Schema& schema = telemetry.schema();
  const StandardColumnIds ids = StandardColumnIds::resolve(schema);
  RangeAccumulator range{schema};
  Decimator decimator{options.plot_points / 2};
  const double nan = std::numeric_limits<double>::quiet_NaN();

  const std::size_t segment_count = plan ? plan->segments.size() : 0;
  // Per segment: the farthest the trunk went along the segment's main axis, in its direction.
  std::vector<std::optional<double>> reach(segment_count);
  std::int32_t highest_segment = -1;
  std::int32_t last_segment = -1;
  // What measures the reach: the trunk's columns where there are any, else the orthosis's
  // measured column (RangeAccumulator::result() makes the same choice for the range).
  const auto recorded = [](const StandardColumnIds::PerAxis& axes) {
    return std::any_of(axes.begin(), axes.end(), [](const auto& id) { return id.has_value(); });
  };
  const StandardColumnIds::PerAxis& reached =
      recorded(ids.trunk_deg) ? ids.trunk_deg : ids.posture_deg;
  std::vector<double> limits(segment_count, nan);
  for (std::size_t i = 0; i < segment_count; ++i) {
    const PadForces& f = plan->segments[i].force_limit_N;
    limits[i] = *std::min_element(f.begin(), f.end());
  }
  // The excursion each segment belongs to: a movement away from neutral, and the holds after it
  // (the patient may still be arriving).
  std::vector<std::int32_t> excursion_of(segment_count, -1);
  for (std::size_t i = 0, current = SIZE_MAX; i < segment_count; ++i) {
    const Segment& s = plan->segments[i];
    if (s.kind == SegmentKind::movement) {
      const TrunkAxis axis = kTrunkAxes[main_axis(s)];
      // Away from neutral, or across it (rotation left to rotation right).
      const bool away =
          std::abs(s.to[axis]) > std::abs(s.from[axis]) + 1e-9 || s.to[axis] * s.from[axis] < 0.0;
      current = away ? i : SIZE_MAX;
    }
    if (current != SIZE_MAX) excursion_of[i] = static_cast<std::int32_t>(current);
  }

  telemetry.for_each([&](std::uint32_t, const std::byte* record) {
    if (options.metrics != nullptr) options.metrics->add(record);
    range.add(record);
    const auto value = [&](const std::optional<std::size_t>& id) {
      return id ? read_value(schema, record, *id) : nan;
    };
    const double t = value(ids.t_s);
    const std::int32_t segment = ids.segment ? static_cast<std::int32_t>(value(ids.segment)) : -1;
    last_segment = segment;
    highest_segment = std::max(highest_segment, segment);
    std::array<double, Decimator::kSeries> v{};
    for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
      v[a] = value(ids.plan_deg[a]);
      v[kTrunkAxisCount + a] = value(reached[a]);
    }
    for (std::size_t p = 0; p < kPadCount; ++p)
      v[2 * kTrunkAxisCount + p] = std::abs(value(ids.pad_N[p]));
    v[Decimator::kSeries - 1] =
        segment >= 0 && static_cast<std::size_t>(segment) < segment_count ? limits[segment] : nan;
    if (std::isfinite(t)) decimator.add(t, v);
    if (segment >= 0 && static_cast<std::size_t>(segment) < segment_count &&
        excursion_of[segment] >= 0) {
      const Segment& s = plan->segments[excursion_of[segment]];
      const std::size_t axis = main_axis(s);
      const double sign = s.to[kTrunkAxes[axis]] >= 0.0 ? 1.0 : -1.0;
      const double went = value(reached[axis]);
      if (std::isfinite(went)) raise(reach[excursion_of[segment]], sign * went);
    }
  });
  out.range = range.result();
  out.series = decimator.finish();

  // Abandoned repetitions, per excursion: an abandoned one is not done, whatever came after.
  std::vector<std::uint32_t> abandoned_in(segment_count, 0);
  std::vector<json> events;
  std::uint64_t bad_lines = 0;
  if (session.read_events(events, bad_lines).ok()) {
    double hold_start = std::numeric_limits<double>::quiet_NaN();  // NaN: no hold open
    for (const json& e : events) {
      const std::string kind = string_of(e, "kind");
      const double t = e.contains("t") && e["t"].is_number() ? e["t"].get<double>() : 0.0;
      if (kind == event_name(EventKind::force_hold)) {
        ++out.force_holds;
        hold_start = t;
      } else if (kind == event_name(EventKind::force_release) && std::isfinite(hold_start)) {
        out.force_hold_s += t - hold_start;
        hold_start = std::numeric_limits<double>::quiet_NaN();
      }
      if (abandons_movement(kind)) {
        ++out.abandoned_movements;
        // The loop names the abandoned segment (0-based, details.segment): it counts against
        // the excursion it belongs to (a hold at the far end belongs to the movement before).
        const json& details = e.value("details", json::object());
        if (plan && details.contains("segment") && details["segment"].is_number_integer()) {
          const auto seg = details["segment"].get<std::int64_t>();
          if (seg >= 0 && static_cast<std::size_t>(seg) < segment_count && excursion_of[seg] >= 0)
            ++abandoned_in[static_cast<std::size_t>(excursion_of[seg])];
        }
      }
      if (identifies_stiffness(kind) && e.contains("details"))
        out.identified_stiffness = e["details"];
      if (auto words = plain_words(kind, string_of(e, "message")))
        out.events.push_back({t, kind, std::move(*words)});
    }
  }
  const bool completed = session.outcome() == Outcome::completed;
  out.plan_known = plan != nullptr;
  if (plan) {
    out.planned_segments = static_cast<std::uint32_t>(segment_count);
    // A segment was got through when a later one was reached, or the therapy completed.
    const auto done = [&](std::size_t i) {
      return static_cast<std::int32_t>(i) < highest_segment ||
             (completed && static_cast<std::int32_t>(i) <= last_segment);
    };
    for (std::size_t i = 0; i < segment_count; ++i)
      out.reached_segments += done(i) ? 1 : 0;
    for (std::size_t p = 0; p < kPadCount; ++p)
      for (const Segment& s : plan->segments)
        if (!out.force_limit_N[p] || s.force_limit_N[p] < *out.force_limit_N[p])
          out.force_limit_N[p] = s.force_limit_N[p];
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> by_statement;
    for (std::size_t i = 0; i < segment_count; ++i) {
      if (excursion_of[i] != static_cast<std::int32_t>(i)) continue;
      const Segment& s = plan->segments[i];
      const std::size_t axis = main_axis(s);
      const double target = s.to[kTrunkAxes[axis]];
      const auto key = std::pair{s.source.line, s.source.column};
      auto [it, fresh] = by_statement.try_emplace(key, out.movements.size());
      if (fresh) {
        MovementFigures m;
        m.line = s.source.line;
        m.direction = std::string{kDirectionNames[direction_index(axis, target >= 0.0)]};
        m.planned_deg = std::abs(target);
        m.label = fmt::format("{} {:g}\u00B0 (line {})", direction_words(m.direction),
                              m.planned_deg, s.source.line);
        out.movements.push_back(std::move(m));
      }
      MovementFigures& m = out.movements[it->second];
      ++m.planned_reps;
      m.abandoned += abandoned_in[i];
      if (done(i) && abandoned_in[i] == 0) {
        ++m.done_reps;
        if (reach[i]) m.achieved_deg.push_back(std::max(0.0, *reach[i]));
      }
    }
  }

  const json& summary = session.manifest().summary;
  if (const auto it = summary.find(key::identified_stiffness); it != summary.end())
    out.identified_stiffness = *it;
  return out;
}

json clinical_json(const ClinicalSummary& s) {
  json movements = json::array();
  for (const MovementFigures& m : s.movements) {
    json achieved = json::array();
    for (double a : m.achieved_deg)
      achieved.push_back(a);
    std::optional<double> best;
    for (double a : m.achieved_deg)
      raise(best, a);
    movements.push_back({{"movement", m.label},
                         {"line", m.line},
                         {"direction", m.direction},
                         {"planned_deg", m.planned_deg},
                         {"planned_repetitions", m.planned_reps},
                         {"done_repetitions", m.done_reps},
                         {"abandoned", m.abandoned},
                         {"achieved_deg", achieved},
                         {"best_achieved_deg", opt(best)}});
  }
  json events = json::array();
  for (const ClinicalEvent& e : s.events)
    events.push_back({{"t_s", e.t_s}, {"kind", e.kind}, {"words", e.words}});
  json limits = json::array();
  for (const auto& l : s.force_limit_N)
    limits.push_back(opt(l));
  json out = range_json(s.range);
  out.update({{key::plan_known, s.plan_known},
              {key::movements, movements},
              {key::planned_segments, s.planned_segments},
              {key::reached_segments, s.reached_segments},
              {key::force_limit_N, limits},
              {key::force_holds, s.force_holds},
              {key::force_hold_s, s.force_hold_s},
              {key::abandoned_movements, s.abandoned_movements},
              {key::events, events}});
  if (!s.plan_known) out[key::plan_problem] = s.plan_problem;
  return out;
}

std::string clinical_text(const ClinicalSummary& s) {
  std::string out;
  const auto line = [&out](const std::string& text) { out += text + "\n"; };
  line("Range of motion   planned  reached (deg)");
  for (const DirectionRange& d : s.range.directions) {
    // Directions neither planned nor reached beyond sensor noise say nothing.
    const bool planned = d.planned_deg && *d.planned_deg >= 0.05;
    const bool reached = d.achieved_deg && *d.achieved_deg >= 0.5;
    if (!planned && !reached) continue;
    line(fmt::format("  {:<26} {:>6}  {:>6}", direction_words(d.name), fixed(d.planned_deg, 1),
                     s.range.reached_known() ? fixed(d.achieved_deg, 1) : "n/a"));
  }
  if (s.range.reached_by == ReachSource::orthosis)
    line(
        "  (reached: the orthosis's column as its sensors measured it; the trunk itself lags it by "
        "the pads' and the tissue's give)");
  else if (!s.range.reached_known())
    line("  (reached: not measured on this plant; the orthosis has no sensor of the trunk itself)");
  line("");
  if (s.plan_known) {
    line("Movements         repetitions done/planned, range reached per repetition (deg)");
    for (const MovementFigures& m : s.movements) {
      std::string reached;
      for (double a : m.achieved_deg)
        reached += fmt::format(" {:.1f}", a);
      line(fmt::format("  {:<40} {:>2}/{:<2}{}{}", m.label, m.done_reps, m.planned_reps,
                       reached.empty() ? std::string{" -"} : reached,
                       m.abandoned ? fmt::format("  ({} abandoned)", m.abandoned) : ""));
    }
    if (s.movements.empty()) line("  none away from neutral");
  } else {
    line("Movements         not available: " + s.plan_problem);
  }
  line("");
  std::string pads, limits;
  for (std::size_t p = 0; p < kPadCount; ++p) {
    pads += fmt::format(" {:>6}", fixed(s.range.max_pad_force_N[p], 1));
    limits += fmt::format(" {:>6}", fixed(s.force_limit_N[p], 0));
  }
  line("Pad forces (N)    shoulders L R, abdomen L R, hips L R");
  line("  highest        " + pads);
  if (s.plan_known) line("  limit          " + limits);
  line(fmt::format("  force holds {} ({:.1f} s in all), abandoned movements {}", s.force_holds,
                   s.force_hold_s, s.abandoned_movements));
  if (s.identified_stiffness.is_object()) {
    std::string text = "  identified stiffness (eq. 5):";
    for (const IdentifiedAxis& a : identified_axes(s.identified_stiffness))
      text += a.stiffness_N_m_per_deg
                  ? fmt::format(" {} {:.3f} N·m/deg;", a.name, *a.stiffness_N_m_per_deg)
                  : fmt::format(" {} none ({});", a.name, a.reason);
    text.pop_back();
    line(text);
  } else if (!s.identified_stiffness.is_null()) {
    line("  identified stiffness " + s.identified_stiffness.dump());
  }
  line("");
  if (s.events.empty()) {
    line("Events            none: the therapy ran without a pause, hold or stop");
  } else {
    line("Events");
    for (const ClinicalEvent& e : s.events)
      line(fmt::format("  {:>8.1f} s  {}", e.t_s, e.words));
  }
  return out;
}

}  // namespace dorsa::sessions
