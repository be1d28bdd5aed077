// The patient registry: one TOML profile (docs/patients.md) per patient under
// $DORSA_HOME/patients/, flat files, no database.
//
//   patients/ID.toml            an active patient's profile (0600; the folder 0700)
//   patients/archive/ID.toml    an archived one: kept, never offered for new sessions
//   patients/.lock              flock'ed by every writer, so two edits cannot lose a write
//
// The registry stores text and knows ids; whether a profile is valid is the caller's to judge
// (dsl::load_patient_profile), so that this library does not depend on the therapy language.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sessions/posix_file.hpp"

namespace dorsa::sessions {

inline constexpr std::size_t kMaxRegistryIdLength = 64;

/// `$DORSA_HOME/patients`, else `$HOME/.local/share/dorsa/patients`; empty when neither is set.
std::filesystem::path default_patients_root();

/// Why `id` cannot name a patient file (nullopt: it can): empty, over-long, `..`, `/`, `\`,
/// control characters, a leading `.` or `-`, or any character outside [A-Za-z0-9_.-].
std::optional<std::string> registry_id_problem(std::string_view id);

struct RegisteredPatient {
  std::string id;
  std::filesystem::path file;
  bool archived = false;
};

/// Held while a process changes the registry; released when destroyed (or the process dies).
class RegistryLock {
 public:
  RegistryLock() = default;
  explicit RegistryLock(FileDescriptor fd) : fd_(std::move(fd)) {}
  bool held() const { return fd_.valid(); }

 private:
  FileDescriptor fd_;
};

class PatientRegistry {
 public:
  explicit PatientRegistry(std::filesystem::path root) : root_(std::move(root)) {}
  const std::filesystem::path& root() const { return root_; }

  /// Makes the folders (0700) if missing and takes the registry's lock. `waiting` is called once
  /// when another process holds it, before blocking until it is free.
  Status lock(RegistryLock& out, const std::function<void()>& waiting = {}) const;

  /// Every patient, active first then archived, each sorted by id. No folder yet: none.
  Status list(std::vector<RegisteredPatient>& out) const;

  /// The patient with exactly this id (active or archived); an error says when there is none,
  /// suggesting an id that differs only by case.
  Status find(std::string_view id, RegisteredPatient& out) const;

  /// A patient whose id equals `id` ignoring case, if any (the duplicate check of add()).
  std::optional<RegisteredPatient> find_ignoring_case(std::string_view id) const;

  /// Writes a new patient's profile. Call with the lock held. Refuses an unsafe id and one that
  /// equals an existing id (active or archived) ignoring case; nothing is written then.
  Status add(std::string_view id, std::string_view profile_text, const RegistryLock& lock) const;

  /// Replaces a patient's profile atomically (temp file, fsync, rename, fsync the folder).
  Status replace(const RegisteredPatient& patient, std::string_view profile_text,
                 const RegistryLock& lock) const;

  /// Moves an active patient to archive/ (atomic rename); their sessions stay where they are.
  Status archive(std::string_view id, const RegistryLock& lock) const;

 private:
  std::filesystem::path root_;
};

/// Writes `contents` to `path` atomically with a temp file of a unique name beside it (so that
/// concurrent writers of different files never share a temp), 0600.
Status write_private_file_atomic(const std::filesystem::path& path, std::string_view contents);

/// Writes and fsyncs a 0600 temp file of a unique name beside `beside`; its name in `temp`.
Status write_private_temp(const std::filesystem::path& beside, std::string_view contents,
                          std::string& temp);

}  // namespace dorsa::sessions
