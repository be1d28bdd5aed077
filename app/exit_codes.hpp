// Exit status of every dorsa command (documented in docs/cli.md). The statuses of a therapy's end
// come from its outcome (dsl/plan/outcome.hpp): a new outcome brings its own status there.
#pragma once

#include "dsl/plan/outcome.hpp"

namespace dorsa::app {

enum ExitCode : int {
  kExitOk = exit_status(Outcome::completed),  ///< success; a therapy ran to its end
  kExitInvalidInput = 1,                      ///< a script or profile with errors
  kExitUsage = 2,  ///< bad arguments, or a file that cannot be read or written
  kExitStopped = exit_status(Outcome::stopped),         ///< stopped by the operator
  kExitSafetyStop = exit_status(Outcome::safety_stop),  ///< the safety supervisor stopped it
  kExitFault = exit_status(Outcome::fault),             ///< a plant or device fault stopped it
  kExitLinkLost = exit_status(Outcome::link_lost),      ///< the link to the master was lost
  kExitNotAttached = exit_status(Outcome::refused),     ///< the attach check refused to start
  kExitInternal = exit_status(Outcome::failed),         ///< a bug in dorsa: one line, never a trace
};
static_assert(kExitOk == 0, "success is 0 for every shell");

}  // namespace dorsa::app
