// dorsa master-sim --link PATH [--body B] [--seed N] [faults…]: an emulated master controller on
// a pseudo-terminal, so that `dorsa run --device PATH` can be tried without the orthosis.
#include <algorithm>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <pthread.h>
#include <signal.h>

#include "app/command.hpp"
#include "app/exit_codes.hpp"
#include "app/realtime_priority.hpp"
#include "device/master/master_emulator.hpp"
#include "device/serial/pseudo_terminal.hpp"
#include "dsl/dsl.hpp"
#include "dsl/text/closest_word.hpp"
#include "engine/plant/body.hpp"

namespace dorsa::app {
namespace {

struct MasterSimOptions {
  std::string link;
  std::string stall;
  int version = device::kProtocolVersion;
  device::EmulatorOptions emulator;
};

/// "MS@SECONDS", e.g. "200@3.5".
bool parse_stall(const std::string& text, double& ms, double& at_s) {
  const std::size_t at = text.find('@');
  if (at == std::string::npos) return false;
  try {
    std::size_t used = 0;
    ms = std::stod(text.substr(0, at), &used);
    if (used != at) return false;
    at_s = std::stod(text.substr(at + 1), &used);
    if (used != text.size() - at - 1) return false;
  } catch (const std::exception&) {
    return false;
  }
  return ms > 0.0 && at_s >= 0.0;
}

}  // namespace

Command add_master_sim_command(CLI::App& parent, const Context& context) {
  auto options = std::make_shared<MasterSimOptions>();
  CLI::App* cli = parent.add_subcommand(
      "master-sim",
      "Emulate the orthosis's master controller on a pseudo-terminal (for `dorsa run --device`)");
  cli->add_option("--link", options->link,
                  "Path of the symlink to the pseudo-terminal's serial side (removed on exit)")
      ->required();
  cli->add_option(
      "--body", options->emulator.body,
      "Body strapped to the simulated orthosis (as `dorsa run --body`; default medium)");
  cli->add_option("--seed", options->emulator.seed,
                  "Seed of the simulation and the faults (default 1)");
  const auto share = CLI::Range(0.0, 1.0);
  cli->add_option("--corrupt", options->emulator.corrupt,
                  "Flip one bit in this share of the bytes, each way (0–1)")
      ->check(share);
  cli->add_option("--drop", options->emulator.drop, "Drop this share of the frames, each way (0–1)")
      ->check(share);
  cli->add_option("--garbage", options->emulator.garbage,
                  "Follow this share of frames with random bytes, and start with some (0–1)")
      ->check(share);
  cli->add_option("--stall", options->stall,
                  "MS@SECONDS: the line goes silent for MS ms, SECONDS after the start");
  cli->add_option("--vanish-at", options->emulator.vanish_at_s,
                  "Disappear (the cable pulled) this many seconds after the start")
      ->check(CLI::NonNegativeNumber);
  cli->add_option("--version", options->version,
                  "Answer the hello with this protocol version (default: the one dorsa speaks)")
      ->check(CLI::Range(0, 255));
  cli->footer(
      "Runs the engine's controllers on the simulated orthosis in real time; its watchdog brings "
      "the orthosis to rest when no reference or heartbeat comes for the configured time "
      "(docs/protocol.md). Ends on SIGINT or SIGTERM, removing the link.\nExit status: 0, 1 "
      "invalid models, 2 usage error or the link path cannot be made.");
  return Command{
      cli, [options, &context] {
        std::ostream& out = *context.out;
        std::ostream& err = *context.err;
        device::EmulatorOptions emulator = options->emulator;
        emulator.models_dir = context.models_dir;
        emulator.version = static_cast<std::uint8_t>(options->version);
        if (!options->stall.empty() &&
            !parse_stall(options->stall, emulator.stall_ms, emulator.stall_at_s)) {
          err << "dorsa: master-sim: --stall '" << options->stall
              << "': expected MS@SECONDS, e.g. 200@3 (a 200 ms silence 3 s after the start)\n";
          return static_cast<int>(kExitUsage);
        }
        const std::vector<std::string> bodies = engine::body_names(context.models_dir);
        if (std::find(bodies.begin(), bodies.end(), emulator.body) == bodies.end()) {
          const std::vector<std::string_view> names(bodies.begin(), bodies.end());
          err << "dorsa: unknown body '" << emulator.body << "'"
              << did_you_mean(emulator.body, names, '\'')
              << " (the bodies are: " << fmt::format("{}", fmt::join(bodies, ", ")) << ")\n";
          return static_cast<int>(kExitUsage);
        }
        Result<std::unique_ptr<device::MasterEmulator>> master =
            device::MasterEmulator::create(emulator);
        dsl::render(err, master.diagnostics, "");
        if (!master.ok()) return static_cast<int>(kExitInvalidInput);

        // SIGINT/SIGTERM are taken synchronously by the emulator's tick (sigtimedwait): no handler.
        sigset_t quit;
        sigemptyset(&quit);
        sigaddset(&quit, SIGINT);
        sigaddset(&quit, SIGTERM);
        sigset_t previous;
        pthread_sigmask(SIG_BLOCK, &quit, &previous);

        std::unique_ptr<device::PseudoTerminal> pty;
        if (const std::string e = device::PseudoTerminal::open(options->link, pty); !e.empty()) {
          pthread_sigmask(SIG_SETMASK, &previous, nullptr);
          err << "dorsa: master-sim: " << e << '\n';
          return static_cast<int>(kExitUsage);
        }
        out << fmt::format(
                   "master-sim: listening on {} ({}), body {}, seed {}, protocol version {}\n",
                   options->link, pty->slave_path().string(), emulator.body, emulator.seed,
                   options->version)
            << std::flush;
        // The master is a microcontroller with its own clock: its emulation keeps time best at
        // the real-time priority Dorsa's loop has too (docs/performance.md, the link).
        out << (request_realtime_priority()
                    ? "master-sim: real-time priority (SCHED_FIFO)\n"
                    : "master-sim: no real-time priority granted; ticks may run late under load\n")
            << std::flush;
        const device::MasterEmulator::End end = (*master.value)->run(*pty, out);
        pty->unlink();
        out << (end == device::MasterEmulator::End::vanished ? "master-sim: gone\n"
                                                             : "master-sim: stopped\n")
            << std::flush;
        pty.reset();
        pthread_sigmask(SIG_SETMASK, &previous, nullptr);
        return static_cast<int>(kExitOk);
      }};
}

}  // namespace dorsa::app
