// Sessions written with the real recorder from crafted signals, for tests with known answers.
#pragma once

#include <algorithm>
#include <filesystem>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "sessions/columns.hpp"
#include "sessions/recorder.hpp"

namespace dorsa::sessions::testing {

/// A fresh, empty folder under the test's temp dir, removed when the test ends.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("dorsa-sessions-test-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline SessionInfo test_info(std::string script = "scripts/lumbar mobilisation B.dorsa",
                             std::string patient = "p0042") {
  SessionInfo info;
  info.software_version = "test";
  info.therapy = "Lumbar mobilisation B";
  info.script_path = std::move(script);
  info.script_text = "therapy \"Lumbar mobilisation B\"\nhold 5 s\n";
  info.patient_id = std::move(patient);
  info.plant = "sim";
  info.plant_model = "medium";
  info.controller = "twisting-implicit";
  info.controller_settings = {{"r1", 70.0}, {"r2", 35.0}};
  info.seed = 7;
  info.control_period_s = 0.01;
  return info;
}

/// Records `ticks` records, `fill(record, ids, k)` setting each; returns the session folder.
inline std::filesystem::path write_session(
    const std::filesystem::path& root, std::size_t ticks,
    const std::function<void(Record&, const StandardColumnIds&, std::size_t)>& fill,
    ColumnOptions columns = {true}, SessionEnd end = {}, RecorderOptions options = {},
    SessionInfo info = test_info()) {
  // Room for every record: a test pushes far faster than any control loop.
  options.ring_records = std::max(options.ring_records, ticks + 1);
  std::unique_ptr<SessionRecorder> recorder;
  const Status created =
      SessionRecorder::create(root, info, standard_columns(columns), options, recorder);
  EXPECT_TRUE(created.ok()) << created.error;
  if (!created.ok()) return {};
  Record record = recorder->make_record();
  const StandardColumnIds ids = StandardColumnIds::resolve(recorder->schema());
  for (std::size_t k = 0; k < ticks; ++k) {
    fill(record, ids, k);
    EXPECT_TRUE(recorder->push(record)) << "record " << k << " dropped";
  }
  const Status finished = recorder->finish(end);
  EXPECT_TRUE(finished.ok()) << finished.error;
  return recorder->folder();
}

/// Sets every standard column of a perfectly tracking, resting orthosis at time t.
inline void fill_at_rest(Record& r, const StandardColumnIds& ids, double t) {
  r.set(*ids.t_s, t);
  r.set(*ids.segment, 0);
  r.set(*ids.mode, 0);
  r.set(*ids.hold, 0);
  for (std::size_t j = 0; j < kJointCount; ++j)
    for (const auto& id :
         {ids.ref_deg[j], ids.ref_vel_deg_s[j], ids.meas_deg[j], ids.vel_est_deg_s[j], ids.duty[j],
          ids.true_deg[j], ids.true_vel_deg_s[j]})
      if (id) r.set(*id, 0.0);
  for (std::size_t p = 0; p < kPadCount; ++p) {
    r.set(*ids.pad_N[p], 0.0);
    if (ids.true_pad_N[p]) r.set(*ids.true_pad_N[p], 0.0);
    if (ids.pad_shear_x_N[p]) r.set(*ids.pad_shear_x_N[p], 0.0);
    if (ids.pad_shear_y_N[p]) r.set(*ids.pad_shear_y_N[p], 0.0);
  }
  for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
    r.set(*ids.plan_deg[a], 0.0);
    if (ids.trunk_deg[a]) r.set(*ids.trunk_deg[a], 0.0);
  }
}

/// A child process records `ticks` records, waits for them to reach the file, then dies by
/// SIGKILL without finishing. Returns the session folder (read from a pipe).
inline std::filesystem::path record_and_die(const std::filesystem::path& root, std::size_t ticks) {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    std::unique_ptr<SessionRecorder> recorder;
    if (!SessionRecorder::create(root, test_info(), standard_columns({true}), {}, recorder).ok())
      ::_exit(1);
    const std::string folder = recorder->folder().string();
    if (::write(fds[1], folder.data(), folder.size()) != static_cast<ssize_t>(folder.size()))
      ::_exit(1);
    ::close(fds[1]);
    Record record = recorder->make_record();
    const StandardColumnIds ids = StandardColumnIds::resolve(recorder->schema());
    for (std::size_t k = 0; k < ticks; ++k) {
      fill_at_rest(record, ids, 0.01 * static_cast<double>(k));
      recorder->push(record);
    }
    recorder->event(0.5, "note", "about to die");
    std::this_thread::sleep_for(std::chrono::milliseconds{600});
    ::raise(SIGKILL);
  }
  ::close(fds[1]);
  std::string folder(4096, '\0');
  const ssize_t n = ::read(fds[0], folder.data(), folder.size());
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  folder.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  return folder;
}

}  // namespace dorsa::sessions::testing
