// An emulated master controller (§3.2, Fig. 14) on a pseudo-terminal: it speaks the protocol,
// runs the engine's 23 joint controllers on the simulated orthosis in real time, keeps its own
// watchdog, and can misbehave on purpose (faults for tests and demos). `dorsa master-sim`.
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <string>

#include "device/codec/message_type.hpp"
#include "dsl/plan/diagnostic.hpp"
#include "engine/plant/simulated_orthosis.hpp"

namespace dorsa::device {

class PseudoTerminal;

struct EmulatorOptions {
  std::filesystem::path models_dir;
  std::string body = "medium";
  std::uint64_t seed = 1;
  std::uint8_t version = kProtocolVersion;  ///< --version: answer hello with another version
  std::uint16_t firmware = 1;
  double corrupt = 0.0;       ///< share of bytes (each way) with one bit flipped
  double drop = 0.0;          ///< share of frames (each way) dropped
  double garbage = 0.0;       ///< share of frames followed by a burst of random bytes
  double stall_ms = 0.0;      ///< the line goes silent this long …
  double stall_at_s = -1.0;   ///< … this long after start (negative: never)
  double vanish_at_s = -1.0;  ///< the master disappears this long after start (negative: never)
  double watchdog_s = 0.25;   ///< until a configure sets it
};

class MasterEmulator {
 public:
  /// The simulated orthosis with `options.body`; errors of its files as diagnostics.
  static Result<std::unique_ptr<MasterEmulator>> create(const EmulatorOptions& options);
  ~MasterEmulator();

  enum class End { signal, vanished, line_error };
  /// Serves the line in real time until SIGINT or SIGTERM (which the caller has blocked) or a
  /// vanish. Logs what happens, one line each, to `log`.
  End run(PseudoTerminal& line, std::ostream& log);

  struct State;

 private:
  explicit MasterEmulator(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace dorsa::device
