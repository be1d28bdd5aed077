// Crash safety with a real SIGKILL: a writer process records a session (paced at real time, and
// at 40× and 100× as a fast-mode simulation runs) and is killed at seeded random moments. The
// session must open, have lost at most the last second of what was pushed, hold exactly the
// pushed data before that, and be marked interrupted by the first reader. A second writer is
// killed while replacing a manifest: the manifest is never torn.
#include <chrono>
#include <cmath>
#include <fstream>
#include <random>
#include <thread>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include "sessions/listing.hpp"
#include "sessions/session_reader.hpp"
#include "tests/sessions/crash_progress.hpp"
#include "tests/sessions/synthetic_session.hpp"

namespace dorsa::sessions {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::CrashProgress;
using testing::TempDir;

constexpr double kT = 0.01;
constexpr double kMaxLoss_s = 1.0;  // issue 3: at most the last 1 s of telemetry is missing

struct Child {
  CrashProgress* progress = nullptr;
  pid_t pid = -1;
};

CrashProgress* make_progress(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC, 0600);
  EXPECT_GE(fd, 0);
  EXPECT_EQ(::ftruncate(fd, sizeof(CrashProgress)), 0);
  void* at = ::mmap(nullptr, sizeof(CrashProgress), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  ::close(fd);
  EXPECT_NE(at, MAP_FAILED);
  return static_cast<CrashProgress*>(at);
}

Child spawn(std::vector<std::string> args, const fs::path& progress_path) {
  Child child;
  child.progress = make_progress(progress_path);
  child.pid = ::fork();
  if (child.pid == 0) {
    std::vector<char*> argv;
    static std::string program = DORSA_CRASH_WRITER;
    argv.push_back(program.data());
    for (std::string& a : args)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  return child;
}

void kill_after(const Child& child, std::chrono::microseconds delay) {
  std::this_thread::sleep_for(delay);
  ASSERT_EQ(::kill(child.pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child.pid, &status, 0), child.pid);
  ASSERT_TRUE(WIFSIGNALED(status))
      << "the writer exited by itself with status " << WEXITSTATUS(status);
  ASSERT_EQ(WTERMSIG(status), SIGKILL);
}

double signal(std::size_t column, std::uint64_t k) {  // as in session_crash_writer.cpp
  return std::sin(0.001 * static_cast<double>(k) + static_cast<double>(column));
}

struct Case {
  double speedup;
  int kills;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.speedup << "x real time, " << c.kills << " kills";
}

class CrashSafety : public ::testing::TestWithParam<Case> {};

TEST_P(CrashSafety, SigkillLosesAtMostTheLastSecond) {
  const Case c = GetParam();
  std::mt19937 rng{20261212u + static_cast<unsigned>(c.speedup)};
  std::uniform_int_distribution<int> delay_ms{40, 2500};
  double worst_loss_s = 0.0;
  for (int kill = 0; kill < c.kills; ++kill) {
    TempDir tmp;
    const Child child = spawn({"record", tmp.path().string(), (tmp.path() / "progress").string(),
                               std::to_string(c.speedup)},
                              tmp.path() / "progress");
    const int delay = delay_ms(rng);
    kill_after(child, std::chrono::milliseconds{delay});
    const std::uint64_t pushed = child.progress->pushed.load();
    SCOPED_TRACE(::testing::Message() << "speedup " << c.speedup << ", killed after " << delay
                                      << " ms, " << pushed << " records pushed");
    if (child.progress->ready.load() == 0) {
      // Killed while creating the folder: whatever is there must list cleanly.
      std::vector<ListedSession> listed;
      if (fs::exists(tmp.path() / "crash")) {
        EXPECT_TRUE(list_sessions(tmp.path(), listed).ok());
      }
      continue;
    }
    EXPECT_EQ(child.progress->refused.load(), 0u) << "the ring overflowed";
    const fs::path folder = child.progress->folder;

    Session session;
    const Status opened = Session::open(folder, session);
    ASSERT_TRUE(opened.ok()) << opened.error;
    EXPECT_TRUE(session.marked_interrupted());
    EXPECT_EQ(session.outcome(), Outcome::interrupted);

    // The records on disk are exactly the first ones pushed, in order, with their values.
    const Schema& schema = session.telemetry().schema();
    std::uint64_t expected = 0;
    bool data_ok = true;
    const TelemetryScan scan =
        session.telemetry().for_each([&](std::uint32_t seq, const std::byte* record) {
          data_ok = data_ok && seq == expected &&
                    read_value(schema, record, 0) == kT * static_cast<double>(seq);
          for (std::size_t col : {std::size_t{5}, schema.size() / 2, schema.size() - 1})
            data_ok =
                data_ok && std::abs(read_value(schema, record, col) - signal(col, seq)) < 1e-6;
          ++expected;
        });
    EXPECT_TRUE(data_ok);
    EXPECT_EQ(scan.corrupt_frames, 0u);
    EXPECT_EQ(scan.missing_seq, 0u);
    EXPECT_LE(scan.frames, pushed);
    const double loss_s = kT * static_cast<double>(pushed - scan.frames);
    worst_loss_s = std::max(worst_loss_s, loss_s);
    EXPECT_LE(loss_s, kMaxLoss_s) << scan.frames << " of " << pushed << " records on disk";
    ASSERT_TRUE(session.manifest().interrupted.has_value());
    EXPECT_EQ(session.manifest().interrupted->ticks_recovered, scan.frames);

    // The manifest on disk is valid JSON and says interrupted; a second reader leaves it.
    std::ifstream in{folder / "manifest.json"};
    const json manifest = json::parse(in, nullptr, false);
    ASSERT_FALSE(manifest.is_discarded());
    EXPECT_EQ(manifest["outcome"], "interrupted");
    Session again;
    ASSERT_TRUE(Session::open(folder, again).ok());
    EXPECT_FALSE(again.marked_interrupted());

    std::vector<json> events;
    std::uint64_t bad_lines = 0;
    ASSERT_TRUE(session.read_events(events, bad_lines).ok());
    EXPECT_LE(bad_lines, 1u);  // at most a torn last line
    ASSERT_FALSE(events.empty());
    EXPECT_EQ(events.back()["kind"], "interrupted");
  }
  std::cout << "[ figures  ] speedup " << c.speedup << ": worst loss " << worst_loss_s
            << " s of telemetry over " << c.kills << " kills\n";
  ::testing::Test::RecordProperty("worst_loss_s", std::to_string(worst_loss_s));
}

INSTANTIATE_TEST_SUITE_P(Paces, CrashSafety,
                         ::testing::Values(Case{1.0, 3}, Case{40.0, 4}, Case{100.0, 3}),
                         [](const auto& info) {
                           return "x" + std::to_string(static_cast<int>(info.param.speedup));
                         });

TEST(CrashSafetyManifest, KilledDuringAReplaceTheManifestIsNeverTorn) {
  std::mt19937 rng{777};
  std::uniform_int_distribution<int> delay_us{2000, 300000};
  for (int kill = 0; kill < 12; ++kill) {
    TempDir tmp;
    const Child child = spawn({"manifest", tmp.path().string(), (tmp.path() / "progress").string()},
                              tmp.path() / "progress");
    kill_after(child, std::chrono::microseconds{delay_us(rng)});
    const std::uint64_t done = child.progress->replaced.load();
    if (done == 0 && !fs::exists(tmp.path() / "manifest.json"))
      continue;  // killed before the first
    std::ifstream in{tmp.path() / "manifest.json"};
    const json m = json::parse(in, nullptr, false);
    ASSERT_FALSE(m.is_discarded()) << "torn manifest after " << done << " replacements";
    // The old one or the new one, nothing else.
    const auto n = m["replacement"].get<std::uint64_t>();
    EXPECT_TRUE(n + 1 == done || n == done) << n << " vs " << done;
  }
}

}  // namespace
}  // namespace dorsa::sessions
