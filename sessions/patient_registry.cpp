#include "sessions/patient_registry.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <system_error>

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace dorsa::sessions {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kProfileExtension = ".toml";
constexpr std::string_view kArchiveFolder = "archive";
constexpr std::string_view kRegistryLockFile = ".lock";

char lower(char c) {
  return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
}

bool equal_ignoring_case(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(),
                                            [](char x, char y) { return lower(x) == lower(y); });
}

fs::path profile_file(const fs::path& folder, std::string_view id) {
  return folder / (std::string{id} + std::string{kProfileExtension});
}

/// The ids of the profiles directly in `folder` (files named ID.toml with a safe id).
Status ids_in(const fs::path& folder, bool archived, std::vector<RegisteredPatient>& out) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return Status::success();
  std::vector<RegisteredPatient> found;
  for (fs::directory_iterator it{folder, ec}, end; !ec && it != end; it.increment(ec)) {
    const fs::path& path = it->path();
    if (path.extension() != kProfileExtension || !it->is_regular_file(ec)) continue;
    const std::string id = path.stem().string();
    if (registry_id_problem(id)) continue;  // not ours (an editor's backup, a stray file)
    found.push_back({id, path, archived});
  }
  if (ec) return Status::failure(errno_message("cannot list", folder, ec.value()));
  std::sort(found.begin(), found.end(),
            [](const RegisteredPatient& a, const RegisteredPatient& b) { return a.id < b.id; });
  out.insert(out.end(), found.begin(), found.end());
  return Status::success();
}

}  // namespace

fs::path default_patients_root() {
  if (const char* home = std::getenv("DORSA_HOME"); home != nullptr && *home != '\0')
    return fs::path{home} / "patients";
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0')
    return fs::path{home} / ".local" / "share" / "dorsa" / "patients";
  return {};
}

std::optional<std::string> registry_id_problem(std::string_view id) {
  if (id.empty()) return "the id is empty";
  if (id.size() > kMaxRegistryIdLength)
    return fmt::format("the id is {} characters long; at most {} are allowed", id.size(),
                       kMaxRegistryIdLength);
  for (const char c : id) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7F) return std::string{"the id contains a control character"};
    if (c == '/' || c == '\\')
      return fmt::format("the id contains `{}`: it would name a file in another folder", c);
  }
  if (id.find("..") != std::string_view::npos)
    return std::string{"the id contains `..`: it could name a file outside the registry"};
  if (id.front() == '.') return std::string{"the id starts with `.`: it would be a hidden file"};
  if (id.front() == '-')
    return std::string{"the id starts with `-`: commands would take it for an option"};
  for (const char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok)
      return fmt::format(
          "the id contains `{}`: use only letters, digits, `_`, `-` and `.` (it names the "
          "patient's files and folders)",
          static_cast<unsigned char>(c) < 0x80 ? std::string(1, c)
                                               : std::string{"a non-ASCII character"});
  }
  return std::nullopt;
}

Status PatientRegistry::lock(RegistryLock& out, const std::function<void()>& waiting) const {
  if (root_.empty()) return Status::failure("no patients folder (set DORSA_HOME or HOME)");
  if (Status s = make_private_dirs(root_ / kArchiveFolder); !s.ok()) return s;
  const fs::path path = root_ / kRegistryLockFile;
  FileDescriptor fd{::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, kPrivateFileMode)};
  if (!fd.valid()) return Status::failure(errno_message("cannot open", path, errno));
  ::fchmod(fd.get(), kPrivateFileMode);
  if (::flock(fd.get(), LOCK_EX | LOCK_NB) != 0) {
    if (errno != EWOULDBLOCK) return Status::failure(errno_message("cannot lock", path, errno));
    if (waiting) waiting();
    while (::flock(fd.get(), LOCK_EX) != 0)
      if (errno != EINTR) return Status::failure(errno_message("cannot lock", path, errno));
  }
  out = RegistryLock{std::move(fd)};
  return Status::success();
}

Status PatientRegistry::list(std::vector<RegisteredPatient>& out) const {
  out.clear();
  if (Status s = ids_in(root_, false, out); !s.ok()) return s;
  return ids_in(root_ / kArchiveFolder, true, out);
}

std::optional<RegisteredPatient> PatientRegistry::find_ignoring_case(std::string_view id) const {
  std::vector<RegisteredPatient> all;
  if (!list(all).ok()) return std::nullopt;
  for (const RegisteredPatient& p : all)
    if (equal_ignoring_case(p.id, id)) return p;
  return std::nullopt;
}

Status PatientRegistry::find(std::string_view id, RegisteredPatient& out) const {
  if (auto problem = registry_id_problem(id))
    return Status::failure(fmt::format("'{}' is not a patient id: {}", id, *problem));
  std::error_code ec;
  for (const bool archived : {false, true}) {
    const fs::path file = profile_file(archived ? root_ / kArchiveFolder : root_, id);
    if (fs::is_regular_file(file, ec)) {
      out = {std::string{id}, file, archived};
      return Status::success();
    }
  }
  if (auto near = find_ignoring_case(id))
    return Status::failure(
        fmt::format("no patient '{}' in {}; did you mean '{}'?", id, root_.string(), near->id));
  return Status::failure(
      fmt::format("no patient '{}' in {} (`dorsa patient list` shows them)", id, root_.string()));
}

Status PatientRegistry::add(std::string_view id, std::string_view profile_text,
                            const RegistryLock& lock) const {
  if (!lock.held()) return Status::failure("the registry must be locked to add a patient");
  if (auto problem = registry_id_problem(id))
    return Status::failure(fmt::format("'{}' cannot be a patient id: {}", id, *problem));
  if (auto existing = find_ignoring_case(id)) {
    if (existing->id == id)
      return Status::failure(fmt::format("patient '{}' already exists{} ({})", id,
                                         existing->archived ? ", archived" : "",
                                         existing->file.string()));
    return Status::failure(fmt::format(
        "'{}' differs only by case from the existing patient '{}'{}: ids must stay distinct on "
        "every file system",
        id, existing->id, existing->archived ? " (archived)" : ""));
  }
  const fs::path file = profile_file(root_, id);
  // link(2) into place: atomic like a rename, but it never replaces a file that exists.
  std::string temp;
  if (Status s = write_private_temp(file, profile_text, temp); !s.ok()) return s;
  const int linked = ::link(temp.c_str(), file.c_str());
  const int error = errno;
  ::unlink(temp.c_str());
  if (linked != 0) return Status::failure(errno_message("cannot create", file, error));
  return fsync_dir(root_);
}

Status PatientRegistry::replace(const RegisteredPatient& patient, std::string_view profile_text,
                                const RegistryLock& lock) const {
  if (!lock.held()) return Status::failure("the registry must be locked to change a patient");
  return write_private_file_atomic(patient.file, profile_text);
}

Status PatientRegistry::archive(std::string_view id, const RegistryLock& lock) const {
  if (!lock.held()) return Status::failure("the registry must be locked to archive a patient");
  RegisteredPatient patient;
  if (Status s = find(id, patient); !s.ok()) return s;
  if (patient.archived) return Status::failure(fmt::format("patient '{}' is already archived", id));
  const fs::path to = profile_file(root_ / kArchiveFolder, id);
  if (::rename(patient.file.c_str(), to.c_str()) != 0)
    return Status::failure(errno_message("cannot move into", to, errno));
  if (Status s = fsync_dir(root_ / kArchiveFolder); !s.ok()) return s;
  return fsync_dir(root_);
}

Status write_private_temp(const fs::path& beside, std::string_view contents, std::string& temp) {
  temp = (beside.parent_path() / ("." + beside.filename().string() + ".XXXXXX")).string();
  FileDescriptor fd{::mkostemp(temp.data(), O_CLOEXEC)};
  if (!fd.valid())
    return Status::failure(errno_message("cannot create a file beside", beside, errno));
  const auto fail = [&](Status s) {
    ::unlink(temp.c_str());
    return s;
  };
  if (::fchmod(fd.get(), kPrivateFileMode) != 0)
    return fail(Status::failure(errno_message("cannot set the mode of", temp, errno)));
  if (Status s = write_all(fd.get(), contents.data(), contents.size(), temp); !s.ok())
    return fail(s);
  // Without this fsync a crash after the rename could leave an empty file under the real name.
  if (::fsync(fd.get()) != 0)
    return fail(Status::failure(errno_message("cannot sync", temp, errno)));
  return Status::success();
}

Status write_private_file_atomic(const fs::path& path, std::string_view contents) {
  std::string temp;
  if (Status s = write_private_temp(path, contents, temp); !s.ok()) return s;
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temp.c_str());
    return Status::failure(errno_message("cannot rename into", path, error));
  }
  return fsync_dir(path.parent_path().empty() ? fs::path{"."} : path.parent_path());
}

}  // namespace dorsa::sessions
