#include "sessions/manifest.hpp"

#include <array>

#include <fmt/format.h>

#include "sessions/posix_file.hpp"

namespace dorsa::sessions {

using nlohmann::json;

json initial_manifest(const SessionInfo& info, std::string_view patient_folder,
                      std::chrono::system_clock::time_point start, const json& telemetry) {
  return json{
      {"format", kManifestFormat},
      {"format_version", kManifestFormatVersion},
      {"software", {{"name", "dorsa"}, {"version", info.software_version}}},
      {"therapy", info.therapy},
      {"script",
       {{"path", info.script_path},
        {"sha256", sha256_hex(info.script_text)},
        {"text", info.script_text}}},
      {"patient", {{"id", std::string{patient_folder}}}},
      {"plant", {{"kind", info.plant}, {"model", info.plant_model}}},
      {"controller",
       {{"name", info.controller},
        {"settings",
         info.controller_settings.is_null() ? json::object() : info.controller_settings}}},
      {"seed", info.seed ? json(*info.seed) : json(nullptr)},
      {"control_period_s", info.control_period_s},
      {"start_utc", utc_iso8601(start)},
      {"end_utc", nullptr},
      {"outcome", outcome_name(Outcome::running)},
      {"counts",
       {{"ticks", 0},
        {"written_records", 0},
        {"dropped_records", 0},
        {"overruns", 0},
        {"events", 0},
        {"dropped_events", 0}}},
      {"telemetry", telemetry},
      {"summary", json::object()},
  };
}

void finish_manifest(json& manifest, Outcome outcome, std::chrono::system_clock::time_point end,
                     const SessionCounts& counts, const json& summary) {
  manifest["outcome"] = outcome_name(outcome);
  manifest["end_utc"] = utc_iso8601(end);
  manifest["counts"] = {{"ticks", counts.ticks},
                        {"written_records", counts.written_records},
                        {"dropped_records", counts.dropped_records},
                        {"overruns", counts.overruns},
                        {"events", counts.events},
                        {"dropped_events", counts.dropped_events}};
  manifest["summary"] = summary.is_null() ? json::object() : summary;
}

std::optional<std::string> validate_manifest(const json& m) {
  if (!m.is_object()) return "it is not a JSON object";
  if (m.value("format", std::string{}) != kManifestFormat)
    return fmt::format("\"format\" is not \"{}\"", kManifestFormat);
  if (!m.contains("format_version") || !m["format_version"].is_number_integer())
    return "\"format_version\" is missing";
  if (m["format_version"].get<int>() > kManifestFormatVersion)
    return fmt::format("format version {} is newer than this dorsa reads ({})",
                       m["format_version"].get<int>(), kManifestFormatVersion);
  for (const char* key : {"therapy", "start_utc", "outcome"})
    if (!m.contains(key) || !m[key].is_string())
      return fmt::format("\"{}\" is missing or not a string", key);
  if (!parse_outcome(m["outcome"].get<std::string>()))
    return fmt::format("unknown outcome {}", m["outcome"].dump());
  for (const char* key : {"patient", "script", "counts", "telemetry", "plant", "controller"})
    if (!m.contains(key) || !m[key].is_object())
      return fmt::format("\"{}\" is missing or not an object", key);
  if (!m["telemetry"].contains("file") || !m["telemetry"]["file"].is_string())
    return "\"telemetry.file\" is missing";
  if (!m["patient"].contains("id") || !m["patient"]["id"].is_string())
    return "\"patient.id\" is missing";
  if (!m.contains("control_period_s") || !m["control_period_s"].is_number() ||
      !(m["control_period_s"].get<double>() > 0.0))
    return "\"control_period_s\" is missing or not positive";
  for (const auto& [key, value] : m["counts"].items())
    if (!value.is_number_unsigned() && !value.is_number_integer())
      return fmt::format("\"counts.{}\" is not a count", key);
  return std::nullopt;
}

}  // namespace dorsa::sessions
