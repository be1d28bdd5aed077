// Reading what the commands are given — scripts, patient profiles — with the errors a user
// needs: unreadable files exit 2, files with errors exit 1 after their diagnostics.
#pragma once

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>

#include "dsl/dsl.hpp"
#include "dsl/plan/kinematic_map.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"
#include "sessions/session_reader.hpp"

namespace dorsa::app {

/// A file's text, or nullopt after `dorsa: cannot read 'PATH': WHY` on err.
std::optional<std::string> read_or_complain(const std::string& path, std::size_t max_bytes,
                                            std::ostream& err);

/// What loading an input gives: the value, or the exit code to leave with.
template <class T>
struct Loaded {
  std::optional<T> value;
  int exit_code = 0;
  explicit operator bool() const { return value.has_value(); }
};

/// `--patient P`: a path when P has a `/` or ends in `.toml`, else the file of the registry's
/// patient of id P (sessions/patient_registry.hpp; archived patients are refused). Nullopt after
/// one line on err saying why.
std::optional<std::string> patient_file(const std::string& given, std::ostream& err);

/// The profile `--patient` names (empty: no profile, which is fine), a path or a registry id as
/// patient_file resolves it. Diagnostics go to err.
Loaded<std::optional<PatientProfile>> load_patient(const std::string& path, std::ostream& err);

/// A script checked into a plan, its text kept (sessions record it). Diagnostics go to err.
struct CheckedScript {
  std::string text;
  Plan plan;
};
Loaded<CheckedScript> load_script(const std::string& path, const dsl::CheckOptions& options,
                                  std::ostream& err);

/// The linear kinematic map at `path`, else the models folder's. Diagnostics go to err.
Loaded<engine::LinearKinematicMap> load_linear_map(const std::string& path,
                                                   const std::filesystem::path& models_dir,
                                                   std::ostream& err);

/// The kinematic map a command plans with: the pad-keeping map of the models folder (what
/// `dorsa run` tracks), or with `linear` the linear map at `linear_path` (else the models
/// folder's), for comparison. Diagnostics go to err.
Loaded<std::unique_ptr<KinematicMap>> load_kinematic_map(bool linear,
                                                         const std::string& linear_path,
                                                         const std::filesystem::path& models_dir,
                                                         std::ostream& err);

/// --sessions, else the default sessions folder (sessions/session_paths.hpp).
std::filesystem::path sessions_root(const std::string& option);

/// A recorded session named as a folder or a path under the sessions root; a dead one is marked
/// interrupted on the way (with a note on err).
Loaded<sessions::Session> open_session(const std::string& given, const std::string& root_option,
                                       std::ostream& err);

}  // namespace dorsa::app
