#include "app/run_session.hpp"

#include <atomic>
#include <ostream>
#include <thread>

#include <fmt/format.h>
#include <pthread.h>
#include <signal.h>

#include "app/exit_codes.hpp"
#include "sessions/metrics.hpp"
#include "sessions/report.hpp"
#include "sessions/session_reader.hpp"

namespace dorsa::app {
namespace {

/// SIGINT and SIGTERM become operator commands: the first a controlled stop, the second an
/// emergency stop. Handled by sigtimedwait on a thread of its own, with the signals blocked
/// everywhere else, so no handler and no global state is needed.
class SignalWatch {
 public:
  explicit SignalWatch(engine::OperatorCommands& commands) {
    sigemptyset(&signals_);
    sigaddset(&signals_, SIGINT);
    sigaddset(&signals_, SIGTERM);
    // Blocked before any other thread (the recorder's) starts, so they all inherit the mask.
    pthread_sigmask(SIG_BLOCK, &signals_, &previous_);
    thread_ = std::thread([this, &commands] {
      int received = 0;
      const timespec poll{0, 100'000'000};
      while (!done_.load(std::memory_order_acquire)) {
        if (sigtimedwait(&signals_, nullptr, &poll) < 0) continue;
        if (++received == 1)
          commands.stop();
        else
          commands.emergency_stop();
      }
    });
  }
  ~SignalWatch() {
    done_.store(true, std::memory_order_release);
    thread_.join();
    pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  }
  SignalWatch(const SignalWatch&) = delete;
  SignalWatch& operator=(const SignalWatch&) = delete;

 private:
  sigset_t signals_{};
  sigset_t previous_{};
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace

int run_session(const RunOptions& options, const Context& context) {
  std::ostream& out = *context.out;
  std::ostream& err = *context.err;

  int status = kExitOk;
  const std::unique_ptr<PreparedRun> run = PreparedRun::prepare(options, context, err, status);
  if (!run) return status;
  const Plan& plan = run->plan();

  engine::OperatorCommands commands;
  // Before the recorder's threads start, so that they all inherit the signal mask; before the
  // handshake, so that a stop asked meanwhile is not lost.
  const SignalWatch signals(commands);
  if (!run->connect(err, status)) return status;  // nothing moved: nothing recorded
  if (!run->start_recording(err)) return kExitUsage;

  out << fmt::format("{}: {} segments, {:.1f} s, {}\n", plan.name, plan.segments.size(),
                     plan.duration_s(), run->describe());
  out.flush();

  const engine::LoopResult result = run->run(commands, nullptr);
  const bool finished = run->finish(result, err);
  const std::filesystem::path folder = run->folder();

  sessions::Session session;
  if (const sessions::Status s = sessions::Session::open(folder, session); !s.ok()) {
    err << "dorsa: cannot read back the session: " << s.error << '\n';
  } else {
    const sessions::Metrics metrics = sessions::compute_metrics(session.telemetry());
    if (options.full_report) {
      out << sessions::report_text(session, metrics);
    } else {
      out << fmt::format("{} after {:.2f} s", outcome_name(result.outcome), result.duration_s);
      if (result.outcome == engine::LoopOutcome::safety_stop ||
          result.outcome == engine::LoopOutcome::fault ||
          result.outcome == engine::LoopOutcome::link_lost ||
          result.outcome == engine::LoopOutcome::refused)
        out << ": " << engine::describe(result.safety);
      if (metrics.max_abs_error_deg)
        out << fmt::format("; settled tracking error max {:.3f} deg ({}), RMS {:.3f} deg",
                           *metrics.max_abs_error_deg, metrics.max_abs_error_joint.value_or("?"),
                           metrics.rms_error_deg.value_or(0.0));
      out << '\n';
    }
  }
  out << folder.string() << '\n';
  out.flush();
  return finished ? exit_status(result.outcome) : kExitInternal;
}

}  // namespace dorsa::app
