// The subcommands of the patient registry and the clinical reports (issue 12), wired in main.cpp
// beside those of command.hpp.
#pragma once

#include "app/command.hpp"

namespace dorsa::app {

Command add_patient_command(CLI::App& parent, const Context& context);
Command add_progress_command(CLI::App& parent, const Context& context);

}  // namespace dorsa::app
