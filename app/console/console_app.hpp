// `dorsa console`: the physiotherapist's screen. Patients, therapies, the run, the live session
// and the sessions' reviews, drawn with ncursesw; the therapy itself runs on a control thread
// exactly as `dorsa run` runs it (PreparedRun), and the screen only reads its snapshots.
#pragma once

#include <cstdint>
#include <string>

#include "app/command.hpp"

namespace dorsa::app::console {

struct ConsoleOptions {
  std::string sessions_root;  ///< empty: the default sessions folder
  std::string patients_dir;   ///< the patient profiles (*.toml) to choose from
  std::string therapies_dir;  ///< the therapy scripts (*.dorsa) to choose from
  std::string script;         ///< opens on the run screen with this therapy ready
  std::string patient;        ///< a profile chosen from the start
  bool sim = false;
  std::string body = "medium";
  std::string controller = "twisting";
  std::string device;           ///< the serial port of the orthosis's master; empty: none
  std::uint32_t baud = 115200;  ///< of `device`
  std::uint64_t seed = 1;
  /// Longest wait for a key between two frames: 50 ms draws 20 frames a second; 0 draws as fast
  /// as the terminal takes it (the test of the engine's independence from the screen).
  int frame_wait_ms = 50;
  std::string frame_times;  ///< when set, each frame's drawing time (ms) is written there at exit
};

/// Exit status: 0 left normally; when a signal (SIGHUP, SIGTERM, SIGINT) ended the console
/// during a therapy, the therapy's status (3 stopped, 4 safety stop, 5 fault); 2 usage.
int run_console(const ConsoleOptions& options, const Context& context);

}  // namespace dorsa::app::console
