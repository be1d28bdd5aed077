#include "sessions/manifest.hpp"

#include <algorithm>
#include <array>
#include <utility>

#include <fmt/format.h>

#include "sessions/posix_file.hpp"

namespace dorsa::sessions {

using nlohmann::json;

Manifest initial_manifest(const SessionInfo& info, std::string_view patient_folder,
                          std::chrono::system_clock::time_point start,
                          ManifestTelemetry telemetry) {
  Manifest m;
  m.software_version = info.software_version;
  m.therapy = info.therapy;
  m.script_path = info.script_path;
  m.script_sha256 = sha256_hex(info.script_text);
  m.script_text = info.script_text;
  m.patient_id = std::string{patient_folder};
  m.plant_kind = info.plant;
  m.plant_model = info.plant_model;
  m.controller = info.controller;
  m.controller_settings =
      info.controller_settings.is_null() ? json::object() : info.controller_settings;
  m.seed = info.seed;
  m.control_period_s = info.control_period_s;
  m.start_utc = utc_iso8601(start);
  m.telemetry = std::move(telemetry);
  return m;
}

void finish_manifest(Manifest& manifest, Outcome outcome, std::chrono::system_clock::time_point end,
                     const SessionCounts& counts, const json& summary) {
  manifest.outcome = outcome;
  manifest.end_utc = utc_iso8601(end);
  manifest.counts = counts;
  manifest.summary = summary.is_null() ? json::object() : summary;
}

namespace {

template <typename T>
json or_null(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

json counts_json(const SessionCounts& c) {
  return {{"ticks", c.ticks},
          {"written_records", c.written_records},
          {"dropped_records", c.dropped_records},
          {"overruns", c.overruns},
          {"events", c.events},
          {"dropped_events", c.dropped_events}};
}

json telemetry_json(const ManifestTelemetry& t) {
  json j{{"file", t.file},
         {"format", t.format},
         {"format_version", t.format_version},
         {"columns", t.columns},
         {"record_bytes", t.record_bytes},
         {"frame_bytes", t.frame_bytes}};
  if (t.compression) j["compression"] = *t.compression;
  if (t.frames_bytes) j["frames_bytes"] = *t.frames_bytes;
  if (t.stored_bytes) j["stored_bytes"] = *t.stored_bytes;
  return j;
}

}  // namespace

json to_json(const Interruption& i) {
  return {{"found_utc", i.found_utc},           {"ticks_recovered", i.ticks_recovered},
          {"first_t_s", or_null(i.first_t_s)},  {"last_t_s", or_null(i.last_t_s)},
          {"corrupt_frames", i.corrupt_frames}, {"corrupt_blocks", i.corrupt_blocks},
          {"torn_bytes", i.torn_bytes},         {"missing_records", i.missing_records}};
}

namespace {

// Every top-level key this version writes; anything else is kept in Manifest::extra.
constexpr std::array kTopLevelKeys{
    "format",    "format_version", "software",          "therapy",  "script",
    "patient",   "plant",          "controller",        "seed",     "control_period_s",
    "start_utc", "end_utc",        "end_utc_estimated", "outcome",  "counts",
    "telemetry", "summary",        "metrics",           "clinical", "interrupted",
    "io_error"};

/// Reads typed fields out of one JSON object; the first problem is kept, named by its dotted
/// path, and every later read is a no-op, so a parse reads straight through.
class FieldReader {
 public:
  FieldReader(const json& object, std::string prefix, std::optional<std::string>& problem)
      : object_(object), prefix_(std::move(prefix)), problem_(problem) {
    if (!problem_ && !object_.is_object())
      problem_ = prefix_.empty() ? std::string{"it is not a JSON object"}
                                 : fmt::format("\"{}\" is not an object", dotted(""));
  }

  /// The sub-object at `key` (required).
  FieldReader object(const char* key) const {
    static const json empty = json::object();
    const json* found = find(key);
    if (!problem_ && (found == nullptr || !found->is_object()))
      problem_ = fmt::format("\"{}\" is missing or not an object", dotted(key));
    return FieldReader{found != nullptr && found->is_object() ? *found : empty, dotted(key),
                       problem_};
  }

  void text(const char* key, std::string& out) const {
    if (const json* v = required(key, "a string", &json::is_string)) out = v->get<std::string>();
  }
  void text(const char* key, std::optional<std::string>& out) const {
    if (const json* v = optional(key, "a string", &json::is_string)) out = v->get<std::string>();
  }
  void count(const char* key, std::uint64_t& out) const {
    if (const json* v = required(key, "a count", &json::is_number_unsigned))
      out = v->get<std::uint64_t>();
  }
  void count(const char* key, std::optional<std::uint64_t>& out) const {
    if (const json* v = optional(key, "a count", &json::is_number_unsigned))
      out = v->get<std::uint64_t>();
  }
  void integer(const char* key, int& out) const {
    if (const json* v = required(key, "an integer", &json::is_number_integer)) out = v->get<int>();
  }
  void number(const char* key, std::optional<double>& out) const {
    if (const json* v = optional(key, "a number", &json::is_number)) out = v->get<double>();
  }
  void positive(const char* key, double& out) const {
    const json* v = required(key, "a number", &json::is_number);
    if (v == nullptr) return;
    if (!(v->get<double>() > 0.0)) {
      problem_ = fmt::format("\"{}\" is not positive", dotted(key));
      return;
    }
    out = v->get<double>();
  }
  void flag(const char* key, bool& out) const {
    if (const json* v = optional(key, "true or false", &json::is_boolean)) out = v->get<bool>();
  }
  /// Any JSON value, absent → left as is.
  void any(const char* key, json& out) const {
    if (const json* v = find(key); v != nullptr && !problem_) out = *v;
  }
  void outcome(const char* key, Outcome& out) const {
    const json* v = required(key, "a string", &json::is_string);
    if (v == nullptr) return;
    if (const std::optional<Outcome> o = parse_outcome(v->get<std::string>())) {
      out = *o;
      return;
    }
    problem_ = fmt::format("unknown outcome {}", v->dump());
  }

  bool failed() const { return problem_.has_value(); }

 private:
  std::string dotted(std::string_view key) const {
    if (prefix_.empty()) return std::string{key};
    return key.empty() ? prefix_ : fmt::format("{}.{}", prefix_, key);
  }
  const json* find(const char* key) const {
    const auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }
  const json* required(const char* key, const char* what, bool (json::*is)() const noexcept) const {
    if (problem_) return nullptr;
    const json* v = find(key);
    if (v == nullptr || !(v->*is)()) {
      problem_ = fmt::format("\"{}\" is missing or not {}", dotted(key), what);
      return nullptr;
    }
    return v;
  }
  // Absent or null: not an error, the field stays unset.
  const json* optional(const char* key, const char* what, bool (json::*is)() const noexcept) const {
    if (problem_) return nullptr;
    const json* v = find(key);
    if (v == nullptr || v->is_null()) return nullptr;
    if (!(v->*is)()) {
      problem_ = fmt::format("\"{}\" is not {}", dotted(key), what);
      return nullptr;
    }
    return v;
  }

  const json& object_;
  std::string prefix_;
  std::optional<std::string>& problem_;
};

}  // namespace

json to_json(const Manifest& m) {
  json j{
      {"format", kManifestFormat},
      {"format_version", m.format_version},
      {"software", {{"name", "dorsa"}, {"version", m.software_version}}},
      {"therapy", m.therapy},
      {"script", {{"path", m.script_path}, {"sha256", m.script_sha256}, {"text", m.script_text}}},
      {"patient", {{"id", m.patient_id}}},
      {"plant", {{"kind", m.plant_kind}, {"model", m.plant_model}}},
      {"controller", {{"name", m.controller}, {"settings", m.controller_settings}}},
      {"seed", or_null(m.seed)},
      {"control_period_s", m.control_period_s},
      {"start_utc", m.start_utc},
      {"end_utc", or_null(m.end_utc)},
      {"outcome", outcome_name(m.outcome)},
      {"counts", counts_json(m.counts)},
      {"telemetry", telemetry_json(m.telemetry)},
      {"summary", m.summary},
  };
  if (m.end_utc_estimated) j["end_utc_estimated"] = true;
  if (!m.metrics.is_null()) j["metrics"] = m.metrics;
  if (!m.clinical.is_null()) j["clinical"] = m.clinical;
  if (m.interrupted) j["interrupted"] = to_json(*m.interrupted);
  if (m.io_error) j["io_error"] = *m.io_error;
  for (const auto& [key, value] : m.extra.items())
    if (!j.contains(key)) j[key] = value;
  return j;
}

std::optional<std::string> parse_manifest(const json& j, Manifest& out) {
  std::optional<std::string> problem;
  const FieldReader top{j, "", problem};
  if (problem) return problem;
  std::string format;
  top.text("format", format);
  if (!problem && format != kManifestFormat)
    return fmt::format("\"format\" is not \"{}\"", kManifestFormat);
  Manifest m;
  top.integer("format_version", m.format_version);
  if (problem) return problem;
  if (m.format_version > kManifestFormatVersion)
    return fmt::format(
        "format version {} is newer than this dorsa reads ({}): read it with a newer dorsa",
        m.format_version, kManifestFormatVersion);
  if (m.format_version < 1)
    return fmt::format("format version {} is not a version dorsa ever wrote", m.format_version);

  top.object("software").text("version", m.software_version);
  top.text("therapy", m.therapy);
  const FieldReader script = top.object("script");
  script.text("path", m.script_path);
  script.text("sha256", m.script_sha256);
  script.text("text", m.script_text);
  top.object("patient").text("id", m.patient_id);
  const FieldReader plant = top.object("plant");
  plant.text("kind", m.plant_kind);
  plant.text("model", m.plant_model);
  const FieldReader controller = top.object("controller");
  controller.text("name", m.controller);
  controller.any("settings", m.controller_settings);
  top.count("seed", m.seed);
  top.positive("control_period_s", m.control_period_s);
  top.text("start_utc", m.start_utc);
  top.text("end_utc", m.end_utc);
  top.flag("end_utc_estimated", m.end_utc_estimated);
  top.outcome("outcome", m.outcome);

  const FieldReader counts = top.object("counts");
  counts.count("ticks", m.counts.ticks);
  counts.count("written_records", m.counts.written_records);
  counts.count("dropped_records", m.counts.dropped_records);
  counts.count("overruns", m.counts.overruns);
  counts.count("events", m.counts.events);
  counts.count("dropped_events", m.counts.dropped_events);

  const FieldReader telemetry = top.object("telemetry");
  telemetry.text("file", m.telemetry.file);
  telemetry.text("format", m.telemetry.format);
  telemetry.integer("format_version", m.telemetry.format_version);
  telemetry.count("columns", m.telemetry.columns);
  telemetry.count("record_bytes", m.telemetry.record_bytes);
  telemetry.count("frame_bytes", m.telemetry.frame_bytes);
  telemetry.text("compression", m.telemetry.compression);
  telemetry.count("frames_bytes", m.telemetry.frames_bytes);
  telemetry.count("stored_bytes", m.telemetry.stored_bytes);

  top.any("summary", m.summary);
  if (!problem && !m.summary.is_object()) return std::string{"\"summary\" is not an object"};
  top.any("metrics", m.metrics);
  top.any("clinical", m.clinical);
  if (j.contains("interrupted") && !j["interrupted"].is_null()) {
    Interruption i;
    const FieldReader r = top.object("interrupted");
    r.text("found_utc", i.found_utc);
    r.count("ticks_recovered", i.ticks_recovered);
    r.number("first_t_s", i.first_t_s);
    r.number("last_t_s", i.last_t_s);
    r.count("corrupt_frames", i.corrupt_frames);
    r.count("corrupt_blocks", i.corrupt_blocks);
    r.count("torn_bytes", i.torn_bytes);
    r.count("missing_records", i.missing_records);
    m.interrupted = std::move(i);
  }
  top.text("io_error", m.io_error);
  if (problem) return problem;

  for (const auto& [key, value] : j.items())
    if (std::find(kTopLevelKeys.begin(), kTopLevelKeys.end(), std::string_view{key}) ==
        kTopLevelKeys.end())
      m.extra[key] = value;
  out = std::move(m);
  return std::nullopt;
}

std::optional<double> figure(const json& figures, std::string_view key) {
  if (!figures.is_object()) return std::nullopt;
  const auto it = figures.find(key);
  if (it == figures.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}

std::optional<std::string> validate_manifest(const json& manifest) {
  Manifest ignored;
  return parse_manifest(manifest, ignored);
}

}  // namespace dorsa::sessions
