// Peak memory of a session against its length (issue 3: flat in session length). Every length
// runs in a child process of its own, so that each peak is that session's alone:
//
//   loop_session_memory [--minutes 3,10,30] [--body medium]
//
// A child sets up (kinematic map, simulation, recorder), runs the session in fast mode recorded
// by the real SessionRecorder into a temporary folder, then reads it back and computes its
// metrics as `dorsa run` does. After each phase it reads its peak resident set (VmHWM) and what is
// resident now, anonymous (heap, stacks) and file-backed (the mapped telemetry), from
// /proc/self/status; the parent adds the child's ru_maxrss from wait4. Each 30-minute session
// takes about a minute on this machine: a benchmark to run on demand (scripts/bench.sh).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bench/loop/bench_support.hpp"
#include "sessions/metrics.hpp"
#include "sessions/session_reader.hpp"

namespace dorsa::engine::bench {
namespace {

/// Memory figures of this process, MiB.
struct Resident {
  double peak = 0.0;  ///< VmHWM
  double anon = 0.0;  ///< RssAnon
  double file = 0.0;  ///< RssFile
};

Resident resident() {
  Resident r;
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    const auto mib = [&line] { return std::atof(line.c_str() + line.find(':') + 1) / 1024.0; };
    if (line.rfind("VmHWM:", 0) == 0) r.peak = mib();
    if (line.rfind("RssAnon:", 0) == 0) r.anon = mib();
    if (line.rfind("RssFile:", 0) == 0) r.file = mib();
  }
  return r;
}

std::string format(const Resident& r) {
  char text[96];
  std::snprintf(text, sizeof text, "%7.1f (%5.1f + %6.1f)", r.peak, r.anon, r.file);
  return text;
}

/// The child: one session of `minutes`, its figures on one line of stdout.
int run_child(int minutes, const std::string& body) {
  const std::string script = long_therapy(minutes);
  const Plan plan = plan_of(script);
  const std::unique_ptr<Simulation> sim = simulation(plan, body);
  const TemporaryFolder folder;
  std::unique_ptr<sessions::SessionRecorder> recorder = recorder_for(*sim, script, folder.path());
  RecorderSink sink(*recorder);
  const Resident set_up = resident();

  OperatorCommands commands;
  const auto start = std::chrono::steady_clock::now();
  LoopSettings settings;
  settings.attach_check = body != "none";  // the free orthosis's pads touch nothing
  const LoopResult result = sim->run(sink, commands, settings);
  const sessions::Status finished = recorder->finish({sessions::Outcome::completed, 0, {}});
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::uint64_t dropped = recorder->dropped();
  const std::filesystem::path session_folder = recorder->folder();
  recorder.reset();
  const Resident after_session = resident();

  sessions::Session session;
  const sessions::Status opened = sessions::Session::open(session_folder, session);
  double rms_deg = -1.0;
  if (opened.ok())
    rms_deg = sessions::compute_metrics(session.telemetry()).rms_error_deg.value_or(-1.0);
  const Resident after_report = resident();
  const auto telemetry_bytes =
      std::filesystem::file_size(session_folder / std::string(sessions::kTelemetryFile));

  std::printf(
      "%4d min  %-9s %-11s %7llu ticks %6.1fx  telemetry %6.1f MiB  dropped %llu  "
      "set-up %s  session %s  read-back %s  rms %.3f deg%s%s\n",
      minutes, body.c_str(), std::string(outcome_name(result.outcome)).c_str(),
      static_cast<unsigned long long>(result.ticks), result.duration_s / wall_s,
      static_cast<double>(telemetry_bytes) / (1024.0 * 1024.0),
      static_cast<unsigned long long>(dropped), format(set_up).c_str(),
      format(after_session).c_str(), format(after_report).c_str(), rms_deg,
      finished.ok() ? "" : ("; finish: " + finished.error).c_str(),
      opened.ok() ? "" : ("; open: " + opened.error).c_str());
  std::fflush(stdout);
  return result.outcome == LoopOutcome::completed && finished.ok() && opened.ok() ? 0 : 1;
}

std::vector<int> parse_minutes(const std::string& list) {
  std::vector<int> minutes;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    const int m = std::atoi(item.c_str());
    if (m < 1 || m > 100) {
      std::fprintf(stderr, "--minutes: '%s' is not a number of minutes in 1..100\n", item.c_str());
      std::exit(2);
    }
    minutes.push_back(m);
  }
  return minutes;
}

}  // namespace
}  // namespace dorsa::engine::bench

int main(int argc, char** argv) {
  using namespace dorsa::engine::bench;
  std::string minutes_list = "3,10,30";
  std::string body = "medium";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--minutes" && i + 1 < argc) {
      minutes_list = argv[++i];
    } else if (arg == "--body" && i + 1 < argc) {
      body = argv[++i];
    } else {
      std::fprintf(stderr,
                   "usage: %s [--minutes 3,10,30] [--body medium]\n"
                   "Peak memory of recorded sessions of each length, each in a child process.\n",
                   argv[0]);
      return arg == "--help" || arg == "-h" ? 0 : 2;
    }
  }
  std::printf(
      "peak RSS MiB (resident anonymous + file-backed) after each phase; "
      "child's ru_maxrss from wait4\n");
  std::fflush(stdout);
  int status_all = 0;
  for (const int minutes : parse_minutes(minutes_list)) {
    const pid_t child = fork();
    if (child < 0) {
      std::perror("fork");
      return 2;
    }
    if (child == 0) _exit(run_child(minutes, body));
    int status = 0;
    rusage usage{};
    if (wait4(child, &status, 0, &usage) != child) {
      std::perror("wait4");
      return 2;
    }
    std::printf("%4d min  ru_maxrss %.1f MiB%s\n", minutes,
                static_cast<double>(usage.ru_maxrss) / 1024.0,
                WIFEXITED(status) && WEXITSTATUS(status) == 0 ? "" : "  (the child failed)");
    std::fflush(stdout);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) status_all = 1;
  }
  return status_all;
}
