// dorsa patient add|list|show|edit|archive: the patient registry under $DORSA_HOME/patients/
// (sessions/patient_registry.hpp), with every profile checked by the therapy language's own
// reader (dsl::load_patient_profile) before it is written.
#include <cstdlib>
#include <ctime>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <sys/wait.h>
#include <toml++/toml.h>
#include <unistd.h>

#include "app/command.hpp"
#include "app/exit_codes.hpp"
#include "app/inputs.hpp"
#include "app/registry_commands.hpp"
#include "app/report_inputs.hpp"
#include "dsl/patient_profile.hpp"
#include "sessions/listing.hpp"
#include "sessions/patient_registry.hpp"
#include "sessions/session_paths.hpp"

namespace dorsa::app {
namespace {

namespace fs = std::filesystem;
using sessions::PatientRegistry;
using sessions::RegisteredPatient;
using sessions::RegistryLock;
using sessions::Status;

struct PatientOptions {
  std::string patients_root;
  std::string sessions_root;
  // add
  std::string id, name, notes, from;
  std::optional<int> born_year;
  bool json = false;
};

PatientRegistry registry_of(const PatientOptions& options) {
  return PatientRegistry{options.patients_root.empty() ? sessions::default_patients_root()
                                                       : fs::path{options.patients_root}};
}

int complain(const Context& context, const std::string& error, int code = kExitUsage) {
  *context.err << "dorsa: " << error << '\n';
  return code;
}

/// Checks a profile's text as `dorsa check --patient` would; diagnostics go to err.
std::optional<PatientProfile> checked(const std::string& text, const std::string& shown_as,
                                      const Context& context) {
  Result<PatientProfile> profile = dsl::load_patient_profile(text, shown_as);
  dsl::render(*context.err, profile.diagnostics, text);
  if (!profile.ok()) return std::nullopt;
  return std::move(*profile.value);
}

RegistryLock lock_or_wait(const PatientRegistry& registry, const Context& context, Status& status) {
  RegistryLock lock;
  status = registry.lock(lock, [&] {
    *context.err << "dorsa: another dorsa is changing the patient registry; waiting for it\n";
    context.err->flush();
  });
  return lock;
}

int run_add(const PatientOptions& options, const Context& context) {
  const PatientRegistry registry = registry_of(options);
  if (auto problem = sessions::registry_id_problem(options.id))
    return complain(context, fmt::format("'{}' cannot be a patient id: {}", options.id, *problem),
                    kExitInvalidInput);
  toml::table table;
  if (!options.from.empty()) {
    const std::optional<std::string> text =
        read_or_complain(options.from, dsl::kMaxProfileBytes, *context.err);
    if (!text) return kExitUsage;
    if (!checked(*text, options.from, context)) return kExitInvalidInput;
    table = toml::parse(*text, options.from);  // valid: the profile reader accepted it
  }
  table.insert_or_assign("id", options.id);
  table.insert_or_assign("name", options.name);
  if (options.born_year) table.insert_or_assign("born_year", *options.born_year);
  if (!options.notes.empty()) table.insert_or_assign("notes", options.notes);
  std::ostringstream text;
  text << "# Patient profile (docs/patients.md), kept by `dorsa patient`\n"
       << toml::toml_formatter{table} << '\n';
  const fs::path target = registry.root() / (options.id + ".toml");
  if (!checked(text.str(), target.string(), context)) return kExitInvalidInput;

  Status status;
  const RegistryLock lock = lock_or_wait(registry, context, status);
  if (!status.ok()) return complain(context, status.error);
  if (Status s = registry.add(options.id, text.str(), lock); !s.ok())
    return complain(context, s.error, kExitInvalidInput);
  *context.out << "added patient " << options.id << " (" << target.string() << ")\n";
  return kExitOk;
}

int run_list(const PatientOptions& options, const Context& context) {
  const PatientRegistry registry = registry_of(options);
  std::vector<RegisteredPatient> patients;
  if (Status s = registry.list(patients); !s.ok()) return complain(context, s.error);
  nlohmann::json listed = nlohmann::json::array();
  std::string table;
  for (const RegisteredPatient& p : patients) {
    std::string text;
    std::string name = "?", problem;
    std::optional<int> born;
    if (sessions::read_file(p.file, text).ok()) {
      Result<PatientProfile> profile = dsl::load_patient_profile(text, p.file.string());
      if (profile.ok()) {
        name = profile.value->name;
        born = profile.value->born_year;
      } else {
        problem = "the profile has errors (`dorsa patient edit` shows them)";
      }
    } else {
      problem = "unreadable";
    }
    listed.push_back({{"id", p.id},
                      {"name", name},
                      {"born_year", born ? nlohmann::json(*born) : nlohmann::json(nullptr)},
                      {"archived", p.archived},
                      {"file", p.file.string()}});
    if (!problem.empty()) listed.back()["problem"] = problem;
    table += fmt::format(
        "{:<20} {:<32} {:>4}  {}{}\n", p.id, name, born ? std::to_string(*born) : std::string{"-"},
        p.archived ? "archived" : "active", problem.empty() ? std::string{} : "  " + problem);
  }
  if (options.json) {
    *context.out << listed.dump(2) << '\n';
  } else if (patients.empty()) {
    *context.out << "no patients registered yet (" << registry.root().string() << ")\n";
  } else {
    *context.out << fmt::format("{:<20} {:<32} {:>4}  {}\n", "id", "name", "born", "status")
                 << table;
  }
  return kExitOk;
}

int run_show(const PatientOptions& options, const Context& context) {
  const PatientRegistry registry = registry_of(options);
  RegisteredPatient patient;
  if (Status s = registry.find(options.id, patient); !s.ok()) return complain(context, s.error);
  std::string text;
  if (Status s = sessions::read_file(patient.file, text); !s.ok())
    return complain(context, s.error);
  const std::optional<PatientProfile> profile = checked(text, patient.file.string(), context);
  if (!profile) return kExitInvalidInput;
  std::size_t count = 0;
  const fs::path sessions_folder =
      sessions_root(options.sessions_root) / sessions::patient_folder_name(profile->id);
  std::error_code ec;
  if (fs::is_directory(sessions_folder, ec))
    for (fs::directory_iterator it{sessions_folder, ec}, end; !ec && it != end; it.increment(ec))
      count += it->is_directory(ec) ? 1 : 0;
  *context.out << fmt::format("Patient   {}{}\nName      {}\n", profile->id,
                              patient.archived ? " (archived)" : "", profile->name)
               << fmt::format("Born      {}\n",
                              profile->born_year ? std::to_string(*profile->born_year) : "-")
               << fmt::format("Sessions  {} in {}\n", count, sessions_folder.string())
               << fmt::format("File      {}\n\n", patient.file.string()) << text;
  if (!text.empty() && text.back() != '\n') *context.out << '\n';
  return kExitOk;
}

/// Runs `$VISUAL`/`$EDITOR` on `file` through the shell (an editor variable may hold options, as
/// `EDITOR="code --wait"` does), waiting for it to end.
Status run_editor(const fs::path& file) {
  const char* editor = std::getenv("VISUAL");
  if (editor == nullptr || *editor == '\0') editor = std::getenv("EDITOR");
  if (editor == nullptr || *editor == '\0')
    return Status::failure("no editor: set EDITOR (or VISUAL), e.g. EDITOR=nano");
  const pid_t pid = ::fork();
  if (pid < 0) return Status::failure("cannot start the editor (fork failed)");
  if (pid == 0) {
    const std::string command = std::string{editor} + " \"$1\"";
    ::execl("/bin/sh", "sh", "-c", command.c_str(), "sh", file.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return Status::failure("lost the editor process");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return Status::failure(fmt::format(
        "the editor '{}' failed ({}); the profile is unchanged", editor,
        WIFEXITED(status) ? fmt::format("exit status {}", WEXITSTATUS(status)) : "killed"));
  return Status::success();
}

int run_edit(const PatientOptions& options, const Context& context) {
  const PatientRegistry registry = registry_of(options);
  RegisteredPatient patient;
  if (Status s = registry.find(options.id, patient); !s.ok()) return complain(context, s.error);
  // The lock is held from reading the profile to writing it back, editor included: a second
  // edit waits and then starts from this one's result, so neither write is lost.
  Status status;
  const RegistryLock lock = lock_or_wait(registry, context, status);
  if (!status.ok()) return complain(context, status.error);
  std::string before;
  if (Status s = sessions::read_file(patient.file, before); !s.ok())
    return complain(context, s.error);

  std::string temp;
  if (Status s = sessions::write_private_temp(patient.file, before, temp); !s.ok())
    return complain(context, s.error);
  const fs::path draft = fs::path{temp};
  const auto cleanup = [&] {
    std::error_code ec;
    fs::remove(draft, ec);
  };
  if (Status s = run_editor(draft); !s.ok()) {
    cleanup();
    return complain(context, s.error);
  }
  std::string after;
  if (Status s = sessions::read_file(draft, after); !s.ok()) {
    cleanup();
    return complain(context, s.error);
  }
  if (after == before) {
    cleanup();
    *context.out << "no change to " << patient.id << '\n';
    return kExitOk;
  }
  const std::optional<PatientProfile> profile = checked(after, patient.file.string(), context);
  std::string problem;
  if (!profile)
    problem = "the edited profile has errors";
  else if (profile->id != patient.id)
    problem = fmt::format(
        "the edit changes the id to '{}': an id names the patient's files and "
        "sessions and cannot change (add a new patient instead)",
        profile->id);
  if (!problem.empty()) {
    fs::path rejected = patient.file;
    rejected += ".rejected";
    std::error_code ec;
    fs::rename(draft, rejected, ec);
    if (ec) cleanup();
    *context.err << "dorsa: " << problem << "; " << patient.file.string() << " is unchanged"
                 << (ec ? std::string{} : "; your edit is kept in " + rejected.string()) << '\n';
    return kExitInvalidInput;
  }
  cleanup();
  if (Status s = registry.replace(patient, after, lock); !s.ok()) return complain(context, s.error);
  *context.out << "saved " << patient.file.string() << '\n';
  return kExitOk;
}

int run_archive(const PatientOptions& options, const Context& context) {
  const PatientRegistry registry = registry_of(options);
  Status status;
  const RegistryLock lock = lock_or_wait(registry, context, status);
  if (!status.ok()) return complain(context, status.error);
  if (Status s = registry.archive(options.id, lock); !s.ok()) return complain(context, s.error);
  *context.out << "archived patient " << options.id
               << " (their sessions are kept; `dorsa progress` still reads them)\n";
  return kExitOk;
}

void add_registry_option(CLI::App* cli, PatientOptions& options) {
  cli->add_option("--patients", options.patients_root,
                  "Patient registry folder (default: $DORSA_HOME/patients, else "
                  "~/.local/share/dorsa/patients)");
}

}  // namespace

Command add_patient_command(CLI::App& parent, const Context& context) {
  auto options = std::make_shared<PatientOptions>();
  CLI::App* cli = parent.add_subcommand(
      "patient", "The patient registry: add, list, show, edit or archive patient profiles");
  cli->require_subcommand(1);
  cli->footer(
      "Profiles are the TOML files of docs/patients.md, kept as $DORSA_HOME/patients/ID.toml "
      "(0600, folders 0700). `--patient ID` of every other command reads them.\n"
      "Exit status: 0 done, 1 an invalid id or profile (nothing written), 2 usage errors or a "
      "registry that cannot be read or written.");

  CLI::App* add = cli->add_subcommand("add", "Register a new patient");
  add->add_option("id", options->id, "The patient's id: letters, digits, _ - . (it names files)")
      ->required();
  add->add_option("--name", options->name, "The patient's name, as the reports show it")
      ->required();
  add->add_option("--born", options->born_year, "Year of birth (checked like the profile's)");
  add->add_option("--notes", options->notes, "Free text for the clinician");
  add->add_option("--from", options->from,
                  "Start from this profile's limits (its id and name are replaced)");
  add_registry_option(add, *options);

  CLI::App* list = cli->add_subcommand("list", "List the registered patients");
  list->add_flag("--json", options->json, "Print a JSON array");
  add_registry_option(list, *options);

  CLI::App* show = cli->add_subcommand("show", "Show one patient's profile");
  show->add_option("id", options->id, "Patient id")->required();
  show->add_option("--sessions", options->sessions_root, "Sessions folder (to count sessions)");
  add_registry_option(show, *options);

  CLI::App* edit = cli->add_subcommand(
      "edit", "Edit a profile with $EDITOR; it is checked on save and kept unchanged if invalid");
  edit->add_option("id", options->id, "Patient id")->required();
  add_registry_option(edit, *options);

  CLI::App* archive = cli->add_subcommand(
      "archive", "Archive a patient: kept with their sessions, no longer offered for new ones");
  archive->add_option("id", options->id, "Patient id")->required();
  add_registry_option(archive, *options);

  return Command{cli, [=, &context]() -> int {
                   if (add->parsed()) return run_add(*options, context);
                   if (list->parsed()) return run_list(*options, context);
                   if (show->parsed()) return run_show(*options, context);
                   if (edit->parsed()) return run_edit(*options, context);
                   if (archive->parsed()) return run_archive(*options, context);
                   return kExitUsage;
                 }};
}

}  // namespace dorsa::app
