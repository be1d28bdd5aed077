// Exit status of every dorsa command (documented in docs/cli.md).
#pragma once

namespace dorsa::app {

enum ExitCode : int {
  kExitOk = 0,            ///< success; a therapy ran to its end
  kExitInvalidInput = 1,  ///< a script or profile with errors
  kExitUsage = 2,         ///< bad arguments, or a file that cannot be read or written
  kExitStopped = 3,       ///< the therapy was stopped by the operator (stop or emergency stop)
  kExitSafetyStop = 4,    ///< the safety supervisor stopped the therapy (force, range, tracking)
  kExitFault = 5,         ///< a fault of the plant or device (sensor, motor) stopped it
  kExitLinkLost = 6,      ///< the link to the orthosis's master controller was lost
  kExitInternal = 70,     ///< a bug in dorsa: reported in one line, never as a trace
};

}  // namespace dorsa::app
