#include "app/inputs.hpp"

#include <ostream>

#include "app/exit_codes.hpp"
#include "dsl/language_limits.hpp"
#include "dsl/text/text_file.hpp"
#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "sessions/patient_registry.hpp"
#include "sessions/session_paths.hpp"

namespace dorsa::app {

std::optional<std::string> read_or_complain(const std::string& path, std::size_t max_bytes,
                                            std::ostream& err) {
  TextFile file = read_text_file(path, max_bytes);
  if (!file.text) err << "dorsa: cannot read '" << path << "': " << file.error << '\n';
  return std::move(file.text);
}

std::optional<std::string> patient_file(const std::string& given, std::ostream& err) {
  if (given.find('/') != std::string::npos || given.ends_with(".toml")) return given;
  const sessions::PatientRegistry registry{sessions::default_patients_root()};
  sessions::RegisteredPatient patient;
  if (const sessions::Status s = registry.find(given, patient); !s.ok()) {
    err << "dorsa: --patient " << given << ": " << s.error
        << " (a profile file is named by a path with a `/` or ending in .toml)\n";
    return std::nullopt;
  }
  if (patient.archived) {
    err << "dorsa: patient '" << given << "' is archived (" << patient.file.string()
        << "): archived patients get no new therapies\n";
    return std::nullopt;
  }
  return patient.file.string();
}

Loaded<std::optional<PatientProfile>> load_patient(const std::string& given, std::ostream& err) {
  if (given.empty()) return {std::optional<PatientProfile>{}, kExitOk};
  const std::optional<std::string> file = patient_file(given, err);
  if (!file) return {std::nullopt, kExitUsage};
  const std::string& path = *file;
  const std::optional<std::string> text = read_or_complain(path, dsl::kMaxProfileBytes, err);
  if (!text) return {std::nullopt, kExitUsage};
  Result<PatientProfile> profile = dsl::load_patient_profile(*text, path);
  dsl::render(err, profile.diagnostics, *text);
  if (!profile.ok()) return {std::nullopt, kExitInvalidInput};
  return {std::optional<PatientProfile>{std::move(*profile.value)}, kExitOk};
}

Loaded<CheckedScript> load_script(const std::string& path, const dsl::CheckOptions& options,
                                  std::ostream& err) {
  std::optional<std::string> text = read_or_complain(path, dsl::kMaxScriptBytes, err);
  if (!text) return {std::nullopt, kExitUsage};
  Result<Plan> plan = dsl::check_script(*text, path, options);
  dsl::render(err, plan.diagnostics, *text);
  if (!plan.ok()) return {std::nullopt, kExitInvalidInput};
  return {CheckedScript{std::move(*text), std::move(*plan.value)}, kExitOk};
}

Loaded<engine::LinearKinematicMap> load_linear_map(const std::string& path,
                                                   const std::filesystem::path& models_dir,
                                                   std::ostream& err) {
  const std::string file =
      path.empty() ? (models_dir / std::string(engine::kKinematicMapFileName)).string() : path;
  const std::optional<std::string> text = read_or_complain(file, dsl::kMaxScriptBytes, err);
  if (!text) return {std::nullopt, kExitUsage};
  Result<engine::LinearKinematicMap> map = engine::parse_linear_kinematic_map(*text, file);
  dsl::render(err, map.diagnostics, *text);
  if (!map.ok()) return {std::nullopt, kExitInvalidInput};
  return {std::move(map.value), kExitOk};
}

Loaded<std::unique_ptr<KinematicMap>> load_kinematic_map(bool linear,
                                                         const std::string& linear_path,
                                                         const std::filesystem::path& models_dir,
                                                         std::ostream& err) {
  if (linear) {
    Loaded<engine::LinearKinematicMap> map = load_linear_map(linear_path, models_dir, err);
    if (!map) return {std::nullopt, map.exit_code};
    return {std::make_unique<engine::LinearKinematicMap>(std::move(*map.value)), kExitOk};
  }
  // Its rows come from the linear map's file: read it first, so that a missing or unreadable one
  // is a usage error (2) with the same words as for --linear.
  if (const Loaded<engine::LinearKinematicMap> rows = load_linear_map("", models_dir, err); !rows)
    return {std::nullopt, rows.exit_code};
  Result<engine::PadConsistentKinematicMap> map =
      engine::PadConsistentKinematicMap::load(models_dir);
  dsl::render(err, map.diagnostics, "");
  if (!map.ok()) return {std::nullopt, kExitInvalidInput};
  return {std::make_unique<engine::PadConsistentKinematicMap>(std::move(*map.value)), kExitOk};
}

std::filesystem::path sessions_root(const std::string& option) {
  return option.empty() ? sessions::default_sessions_root() : std::filesystem::path{option};
}

Loaded<sessions::Session> open_session(const std::string& given, const std::string& root_option,
                                       std::ostream& err) {
  const std::filesystem::path root = sessions_root(root_option);
  const std::filesystem::path folder = sessions::resolve_session(given, root);
  if (folder.empty()) {
    err << "dorsa: no session '" << given << "' (neither a folder nor one under "
        << (root.empty() ? std::string{"the sessions folder"} : root.string()) << ")\n";
    return {std::nullopt, kExitUsage};
  }
  sessions::Session session;
  if (const sessions::Status s = sessions::Session::open(folder, session); !s.ok()) {
    err << "dorsa: " << s.error << '\n';
    return {std::nullopt, kExitUsage};
  }
  if (session.marked_interrupted())
    err << "dorsa: note: " << folder.string()
        << " was never closed (its writer died); marked interrupted\n";
  return {std::move(session), kExitOk};
}

}  // namespace dorsa::app
