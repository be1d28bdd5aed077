// A patient's sessions over time (`dorsa progress`): one entry per session folder, oldest first,
// read from the manifests and event logs (the range and force figures the recorder kept), so
// that a hundred sessions read in well under a second. Damaged folders are entries too.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "sessions/html_report.hpp"
#include "sessions/posix_file.hpp"

namespace dorsa::sessions {

/// The entry of one session folder; `relative` is how `dorsa report` names it.
ProgressEntry progress_entry(const std::filesystem::path& folder, const std::string& relative);

/// Every session under root/PATIENT_FOLDER, oldest first (none when the folder does not exist).
Status patient_progress(const std::filesystem::path& root, const std::string& patient_id,
                        std::vector<ProgressEntry>& out);

}  // namespace dorsa::sessions
