#include "sessions/child_process.hpp"

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <thread>

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace dorsa::sessions {

namespace fs = std::filesystem;

Status run_child(const std::vector<std::string>& argv, const fs::path& workdir,
                 std::chrono::milliseconds limit, ChildResult& result) {
  result = {};
  if (argv.empty()) return Status::failure("no program to run");
  const fs::path log = workdir / ".child-output";
  FileDescriptor out;
  if (Status s = open_private_file(log, false, false, out); !s.ok()) return s;
  std::vector<char*> args;
  for (const std::string& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);

  const pid_t pid = ::fork();
  if (pid < 0) return Status::failure(errno_message("cannot start", argv[0], errno));
  if (pid == 0) {
    // The child: its own process group (so that a kill reaches what it starts), no stdin.
    ::setpgid(0, 0);
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, 0);
    ::dup2(out.get(), 1);
    ::dup2(out.get(), 2);
    if (::chdir(workdir.c_str()) != 0) ::_exit(126);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  out.close();
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int status = 0;
  bool timed_out = false;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) return Status::failure("lost the child process");
    if (std::chrono::steady_clock::now() >= deadline) {
      ::kill(-pid, SIGKILL);
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::string text;
  if (read_file(log, text).ok()) {
    if (text.size() > 4096) text.erase(0, text.size() - 4096);
    result.output = text;
  }
  std::error_code ec;
  fs::remove(log, ec);
  if (timed_out)
    return Status::failure(fmt::format("{} did not finish within {} s and was stopped", argv[0],
                                       limit.count() / 1000.0));
  if (WIFEXITED(status)) {
    result.exit_status = WEXITSTATUS(status);
    if (result.exit_status == 127)
      return Status::failure(fmt::format("cannot run {}: not installed, or not on PATH", argv[0]));
    if (result.exit_status != 0)
      return Status::failure(fmt::format("{} failed (exit status {}): {}", argv[0],
                                         result.exit_status, result.output));
    return Status::success();
  }
  return Status::failure(fmt::format("{} was killed by signal {}", argv[0],
                                     WIFSIGNALED(status) ? WTERMSIG(status) : 0));
}

Status TempFolder::create(std::string_view prefix, TempFolder& out) {
  std::error_code ec;
  fs::path base = fs::temp_directory_path(ec);
  if (ec) base = "/tmp";
  std::string name = (base / (std::string{prefix} + "-XXXXXX")).string();
  if (::mkdtemp(name.data()) == nullptr)
    return Status::failure(errno_message("cannot create a temporary folder in", base, errno));
  out = TempFolder{};
  out.path_ = name;
  return Status::success();
}

TempFolder& TempFolder::operator=(TempFolder&& other) noexcept {
  if (this != &other) {
    std::error_code ec;
    if (!path_.empty()) fs::remove_all(path_, ec);
    path_ = std::exchange(other.path_, {});
  }
  return *this;
}

TempFolder::~TempFolder() {
  std::error_code ec;
  if (!path_.empty()) fs::remove_all(path_, ec);
}

}  // namespace dorsa::sessions
