// Running a helper program (gnuplot for the plots, Chromium for PDF) as a child process: its
// arguments as a vector (no shell), no standard input, its output to files, a time limit after
// which it is killed, and an error that says which program failed and what it said.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "sessions/posix_file.hpp"

namespace dorsa::sessions {

struct ChildResult {
  int exit_status = -1;  ///< the child's exit status; -1 killed or not started
  std::string output;    ///< its stdout and stderr, the last 4 KiB
};

/// Runs argv[0] (found on PATH) with `argv`, in `workdir`, waiting at most `limit`.
/// The status fails when it cannot start, exits non-zero or runs out of time.
Status run_child(const std::vector<std::string>& argv, const std::filesystem::path& workdir,
                 std::chrono::milliseconds limit, ChildResult& result);

/// A private temporary folder (0700), removed with everything in it when destroyed.
class TempFolder {
 public:
  static Status create(std::string_view prefix, TempFolder& out);
  TempFolder() = default;
  TempFolder(TempFolder&& other) noexcept : path_(std::exchange(other.path_, {})) {}
  TempFolder& operator=(TempFolder&& other) noexcept;
  ~TempFolder();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace dorsa::sessions
