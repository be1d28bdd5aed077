// Exit status of every dorsa command (documented in docs/cli.md).
#pragma once

namespace dorsa::app {

enum ExitCode : int {
  kExitOk = 0,            ///< success; a therapy ran to its end
  kExitInvalidInput = 1,  ///< a script or profile with errors
  kExitUsage = 2,         ///< bad arguments, or a file that cannot be read or written
  kExitStopped = 3,       ///< the therapy was stopped by the operator (stop or emergency stop)
  kExitSafetyStop = 4,    ///< the safety supervisor stopped the therapy (force, range, tracking)
  kExitFault = 5,         ///< a fault of the plant or device (sensor, link, motor) stopped it
  kExitNotAttached = 6,   ///< the attach check refused to start: a pad reads no contact
  kExitInternal = 70,     ///< a bug in dorsa: reported in one line, never as a trace
};

}  // namespace dorsa::app
