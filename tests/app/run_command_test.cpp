// `dorsa run --sim` and `dorsa demo` end to end: the real binary, real sessions on disk, real
// signals. The simulated orthosis runs ~40× real time, so the scripts here are short; the signal
// tests pace the loop by the clock (--realtime) so that "when" means something.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>

#include "tests/support/process.hpp"

namespace dorsa {
namespace {

namespace fs = std::filesystem;
using testing::last_line;
using testing::Process;
using testing::ProcessResult;
using testing::run_process;

class RunCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("dorsa-run-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    sessions_ = dir_ / "sessions";
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string script(const std::string& name, const std::string& text) const {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }

  /// A therapy of about `seconds` that ends at neutral, within the default speed limit.
  std::string therapy(double seconds) const {
    std::ostringstream text;
    text << "therapy \"test\"\n";
    for (double t = 0.0; t + 8.0 <= seconds; t += 8.0)
      text << "flexion 10 deg in 4 s\nneutral in 4 s\n";
    return script("therapy.dorsa", text.str());
  }

  std::vector<std::string> dorsa(std::vector<std::string> args) const {
    args.insert(args.begin(), DORSA_EXECUTABLE);
    return args;
  }

  ProcessResult run(std::vector<std::string> args) const {
    return run_process(dorsa(std::move(args)), dir_);
  }

  static nlohmann::json read_json(const fs::path& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in, nullptr, false);
  }

  static unsigned mode_of(const fs::path& path) {
    struct stat st {};
    ::stat(path.c_str(), &st);
    return st.st_mode & 07777;
  }

  static std::vector<nlohmann::json> events(const fs::path& folder) {
    std::vector<nlohmann::json> out;
    std::ifstream in(folder / "events.jsonl");
    for (std::string line; std::getline(in, line);)
      out.push_back(nlohmann::json::parse(line, nullptr, false));
    return out;
  }

  static bool has_event(const std::vector<nlohmann::json>& all, const std::string& kind) {
    for (const nlohmann::json& e : all)
      if (e.is_object() && e.value("kind", "") == kind) return true;
    return false;
  }

  fs::path dir_;
  fs::path sessions_;
};

TEST_F(RunCommand, ATherapyRunsToItsEndAndIsRecordedAsAPrivateSession) {
  const std::string path = therapy(8.0);
  const ProcessResult r = run(
      {"run", path, "--sim", "--dummy", "medium", "--sessions", sessions_.string(), "--seed", "7"});
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path folder = last_line(r.out);
  ASSERT_TRUE(fs::is_directory(folder)) << r.out;
  EXPECT_EQ(folder.parent_path().filename(), "anonymous");
  EXPECT_NE(folder.filename().string().find("therapy"), std::string::npos);
  EXPECT_NE(r.out.find("completed after"), std::string::npos) << r.out;

  EXPECT_EQ(mode_of(folder), 0700u);
  for (const char* file : {"manifest.json", "telemetry.dtlm", "events.jsonl"}) {
    ASSERT_TRUE(fs::exists(folder / file)) << file;
    EXPECT_EQ(mode_of(folder / file), 0600u) << file;
  }
  const nlohmann::json manifest = read_json(folder / "manifest.json");
  ASSERT_TRUE(manifest.is_object());
  EXPECT_EQ(manifest.dump().find("\"completed\"") != std::string::npos, true) << manifest.dump(2);
  EXPECT_NE(manifest.dump().find("flexion 10 deg in 4 s"), std::string::npos);  // script text
  EXPECT_NE(manifest.dump().find("twisting"), std::string::npos);               // controller
  EXPECT_NE(manifest.dump().find("medium"), std::string::npos);                 // body
  EXPECT_TRUE(has_event(events(folder), "start"));
  EXPECT_TRUE(has_event(events(folder), "complete"));

  // The report of what was recorded: 8 s of therapy plus the 0.5 s tail, tracked closely.
  const ProcessResult report = run({"report", folder.string(), "--json"});
  ASSERT_EQ(report.status, 0) << report.err;
  const nlohmann::json figures = nlohmann::json::parse(report.out, nullptr, false);
  ASSERT_TRUE(figures.is_object()) << report.out;
  EXPECT_EQ(figures["outcome"], "completed");
  EXPECT_NEAR(figures["duration_s"].get<double>(), 8.5, 0.05);
  EXPECT_LT(figures["max_abs_error_deg"].get<double>(), 1.0);
  EXPECT_EQ(figures["joints"].size(), 23u);
}

TEST_F(RunCommand, APatientsSessionsAreFiledUnderTheirId) {
  const std::string profile = script("p.toml",
                                     "id = \"p0042\"\nname = \"Test Patient\"\n\n[maxima]\n"
                                     "flexion_deg = 30\n");
  const ProcessResult r = run({"run", therapy(8.0), "--sim", "--dummy", "none", "--free-orthosis",
                               "--patient", profile, "--sessions", sessions_.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path folder = last_line(r.out);
  EXPECT_EQ(folder.parent_path().filename(), "p0042");
  EXPECT_EQ(read_json(folder / "manifest.json").dump().find("Test Patient"), std::string::npos)
      << "the manifest names the patient by id only";
}

TEST_F(RunCommand, BadArgumentsGiveClearErrors) {
  const std::string good = therapy(8.0);
  struct Case {
    std::vector<std::string> args;
    int status;
    std::string says;
  };
  const std::vector<Case> cases{
      {{"run", good}, 2, "--sim"},
      {{"run", good, "--sim", "--dummy", "mediun"},
       2,
       "unknown dummy 'mediun'; did you mean 'medium'? (the bodies are: "},
      {{"run", good, "--sim", "--controller", "twistng"},
       2,
       "unknown controller 'twistng'; did you mean 'twisting'?"},
      {{"run", (dir_ / "missing.dorsa").string(), "--sim"}, 2, "cannot read"},
      {{"run", dir_.string(), "--sim"}, 2, "cannot read"},
      {{"run", good, "--sim", "--patient", (dir_ / "nobody.toml").string()}, 2, "cannot read"},
      {{"run", good, "--sim", "--sessions", (dir_ / "therapy.dorsa" / "below-a-file").string()},
       2,
       "cannot record the session"},
      {{"run", good, "--sim", "--seed", "minus one"}, 2, "seed"},
      {{"run", script("bad.dorsa", "therapy \"x\"\nflexon 10 deg in 4 s\n"), "--sim"},
       1,
       "did you mean `flexion`?"},
  };
  for (const Case& c : cases) {
    const ProcessResult r = run(c.args);
    EXPECT_EQ(r.status, c.status) << c.args.back() << "\n" << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("terminate called"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(sessions_)) << "no session for a run that never started";
}

TEST_F(RunCommand, SigintStopsTheTherapyAlongItsPath) {
  Process p(dorsa({"run", therapy(24.0), "--sim", "--dummy", "soft", "--realtime", "--sessions",
                   sessions_.string()}),
            dir_);
  ASSERT_TRUE(p.wait_for_output("segments", std::chrono::seconds(20))) << p.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  p.signal(SIGINT);
  EXPECT_EQ(p.wait(), 3) << p.err();  // stopped by the operator
  const fs::path folder = last_line(p.out());
  const nlohmann::json manifest = read_json(folder / "manifest.json");
  EXPECT_NE(manifest.dump().find("\"stopped\""), std::string::npos) << manifest.dump(2);
  const std::vector<nlohmann::json> log = events(folder);
  EXPECT_TRUE(has_event(log, "stop"));
  EXPECT_FALSE(has_event(log, "emergency_stop"));
  // A controlled stop: about 1.5 s of therapy, 0.5 s to slow down, 0.5 s held, 0.5 s recorded.
  const ProcessResult report = run({"report", folder.string(), "--json"});
  const nlohmann::json figures = nlohmann::json::parse(report.out, nullptr, false);
  EXPECT_GT(figures["duration_s"].get<double>(), 2.5);
  EXPECT_LT(figures["duration_s"].get<double>(), 8.0);
}

TEST_F(RunCommand, ASecondSignalIsAnEmergencyStop) {
  Process p(dorsa({"run", therapy(24.0), "--sim", "--dummy", "soft", "--realtime", "--sessions",
                   sessions_.string()}),
            dir_);
  ASSERT_TRUE(p.wait_for_output("segments", std::chrono::seconds(20))) << p.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  p.signal(SIGTERM);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  p.signal(SIGINT);
  EXPECT_EQ(p.wait(), 3) << p.err();
  const std::vector<nlohmann::json> log = events(last_line(p.out()));
  EXPECT_TRUE(has_event(log, "stop"));
  EXPECT_TRUE(has_event(log, "emergency_stop"));
}

TEST_F(RunCommand, ASigkillLosesAtMostTheLastSecondAndTheSessionIsFoundInterrupted) {
  std::mt19937 random(20261212);
  for (int attempt = 0; attempt < 3; ++attempt) {
    const fs::path sessions = sessions_ / std::to_string(attempt);
    Process p(dorsa({"run", therapy(40.0), "--sim", "--dummy", "medium", "--realtime", "--sessions",
                     sessions.string()}),
              dir_);
    ASSERT_TRUE(p.wait_for_output("segments", std::chrono::seconds(20))) << p.err();
    const auto loop_started = std::chrono::steady_clock::now();
    const int delay_ms = std::uniform_int_distribution<int>(1500, 5000)(random);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    p.signal(SIGKILL);
    const double killed_at_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_started).count();
    EXPECT_EQ(p.wait(), 128 + SIGKILL);

    // The folder is not printed (the process died); it is the only one under the root.
    std::vector<fs::path> folders;
    for (const auto& patient : fs::directory_iterator(sessions))
      for (const auto& session : fs::directory_iterator(patient.path()))
        folders.push_back(session.path());
    ASSERT_EQ(folders.size(), 1u);
    const fs::path folder = folders.front();
    EXPECT_NE(read_json(folder / "manifest.json").dump().find("\"running\""), std::string::npos);

    const ProcessResult report = run({"report", folder.string(), "--json"});
    ASSERT_EQ(report.status, 0) << report.err;
    EXPECT_NE(report.err.find("marked interrupted"), std::string::npos) << report.err;
    const nlohmann::json figures = nlohmann::json::parse(report.out, nullptr, false);
    EXPECT_EQ(figures["outcome"], "interrupted");
    // Paced by the clock, the recording had reached about killed_at_s: at most 1 s is missing.
    const double recorded_s = figures["duration_s"].get<double>();
    EXPECT_GT(recorded_s, killed_at_s - 1.0) << "killed after " << killed_at_s << " s";
    EXPECT_LT(recorded_s, killed_at_s + 0.5);
    EXPECT_NE(read_json(folder / "manifest.json").dump().find("\"interrupted\""),
              std::string::npos);
    const ProcessResult listing = run({"sessions", "--sessions", sessions.string()});
    EXPECT_NE(listing.out.find("interrupted"), std::string::npos) << listing.out;
  }
}

TEST_F(RunCommand, TheDemoRunsTheExampleAndPrintsItsReport) {
  // The whole demo is a 10-minute therapy (~15 s here); its report is the point.
  const ProcessResult r = run({"demo", "--sessions", sessions_.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("Lumbar mobilisation B"), std::string::npos);
  EXPECT_NE(r.out.find("eq. 31"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("medium"), std::string::npos);
  EXPECT_TRUE(fs::is_directory(last_line(r.out)));
}

}  // namespace
}  // namespace dorsa
