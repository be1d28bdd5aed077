#include "app/report_inputs.hpp"

#include <ostream>

#include "dsl/dsl.hpp"
#include "dsl/patient_profile.hpp"
#include "sessions/child_process.hpp"
#include "sessions/patient_registry.hpp"

namespace dorsa::app {

namespace fs = std::filesystem;

ReplayedPlan replay_plan(const sessions::Session& session) {
  const std::string& text = session.manifest().script_text;
  const std::string& path = session.manifest().script_path;
  if (text.empty()) return {std::nullopt, "the session kept no script text"};
  Result<Plan> plan = dsl::check_script(text, path);
  if (!plan.ok()) {
    std::string first = "it has errors";
    for (const auto& d : plan.diagnostics)
      if (d.severity == Severity::error) {
        first = d.message;
        break;
      }
    return {std::nullopt, "the session's script no longer checks with this dorsa (" + first + ")"};
  }
  return {std::move(*plan.value), ""};
}

sessions::PatientDisplay patient_display(const std::string& id) {
  sessions::PatientDisplay display{id, "", std::nullopt};
  const sessions::PatientRegistry registry{sessions::default_patients_root()};
  sessions::RegisteredPatient patient;
  if (id.empty() || !registry.find(id, patient).ok()) return display;
  std::string text;
  if (!sessions::read_file(patient.file, text).ok()) return display;
  Result<PatientProfile> profile = dsl::load_patient_profile(text, patient.file.string());
  if (!profile.ok()) return display;
  display.name = profile.value->name;
  display.born_year = profile.value->born_year;
  return display;
}

sessions::PatientDisplay patient_display(const sessions::Session& session) {
  const std::string& id = session.manifest().patient_id;
  return patient_display(id.empty() ? std::string{"anonymous"} : id);
}

namespace {

bool write_private(const fs::path& path, const std::string& text, std::ostream& err) {
  sessions::FileDescriptor fd;
  sessions::Status s = sessions::open_private_file(path, false, false, fd);
  if (s.ok()) s = sessions::write_all(fd.get(), text.data(), text.size(), path);
  if (!s.ok()) err << "dorsa: " << s.error << '\n';
  return s.ok();
}

}  // namespace

bool write_output(const std::string& html_path, const std::string& pdf_path,
                  const std::string& html, const sessions::RenderOptions& render,
                  std::ostream& err) {
  if (!html_path.empty() && !write_private(html_path, html, err)) return false;
  if (pdf_path.empty()) return true;
  fs::path source = html_path;
  sessions::TempFolder temp;
  if (source.empty()) {
    if (const sessions::Status s = sessions::TempFolder::create("dorsa-report", temp); !s.ok()) {
      err << "dorsa: " << s.error << '\n';
      return false;
    }
    source = temp.path() / "report.html";
    if (!write_private(source, html, err)) return false;
  }
  if (const sessions::Status s = sessions::html_to_pdf(source, pdf_path, render); !s.ok()) {
    err << "dorsa: " << s.error << '\n';
    return false;
  }
  return true;
}

}  // namespace dorsa::app
