// One recorded therapy, as `dorsa run` (--sim or --device) and `dorsa demo` run it: a PreparedRun
// driven on this thread, SIGINT/SIGTERM as operator commands, then a summary. Prints the session
// folder as the last line.
#pragma once

#include "app/command.hpp"
#include "app/prepared_run.hpp"

namespace dorsa::app {

/// On the simulated orthosis, or with options.device on the orthosis's master controller over its
/// serial line (device/): the references go to the master, whose controllers drive the joints;
/// the supervisor and the record are the same as in simulation.
/// Exit status: 0 completed, 1 invalid script/profile/models, 2 usage, unwritable sessions or a
/// port that cannot be opened, 3 stopped by the operator, 4 safety stop, 5 fault (also a master
/// that does not answer or is incompatible: nothing is recorded then, nothing moved), 6 link
/// lost, 7 refused: a pad not attached.
int run_session(const RunOptions& options, const Context& context);

}  // namespace dorsa::app
