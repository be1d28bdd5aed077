// `dorsa check` end to end: the real binary run as a process, its exit status, stdout and stderr.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tests/support/process.hpp"

namespace {

namespace fs = std::filesystem;

using Outcome = dorsa::testing::ProcessResult;

/// Runs `dorsa args…` in the source folder (the examples are named relative to it), with the
/// environment's models folder, collecting both streams. Its output files live in a folder of
/// their own, apart from the scripts a test writes.
Outcome dorsa(const std::vector<std::string>& args) {
  std::vector<std::string> argv{DORSA_EXECUTABLE};
  argv.insert(argv.end(), args.begin(), args.end());
  const fs::path streams =
      fs::temp_directory_path() / ("dorsa-check-streams-" + std::to_string(getpid()));
  fs::create_directories(streams);
  Outcome run = dorsa::testing::run_process(argv, streams, {}, DORSA_SOURCE_DIR);
  fs::remove_all(streams);
  return run;
}

/// A scratch folder of this test, removed at the end.
class CheckCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("dorsa-check-test-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path.string();
  }

  fs::path dir_;
};

std::vector<std::string> examples() {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(fs::path(DORSA_SOURCE_DIR) / "examples"))
    if (entry.path().extension() == ".dorsa")
      names.push_back("examples/" + entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST_F(CheckCommand, EveryExampleIsValid) {
  const std::vector<std::string> files = examples();
  ASSERT_GE(files.size(), 7u);
  const Outcome run = dorsa([&] {
    std::vector<std::string> args{"check"};
    args.insert(args.end(), files.begin(), files.end());
    return args;
  }());
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(run.err, "");
  for (const std::string& file : files)
    EXPECT_NE(run.out.find(file + ": ok, "), std::string::npos) << file << "\n" << run.out;
}

TEST_F(CheckCommand, SummarisesTheIssueExample) {
  const Outcome run = dorsa({"check", "examples/lumbar-mobilisation-b.dorsa"});
  EXPECT_EQ(run.status, 0);
  EXPECT_EQ(run.out,
            "examples/lumbar-mobilisation-b.dorsa: ok, 54 segments, 9:46 (586.0 s), peak speed "
            "7.52 deg/s\n");
  EXPECT_EQ(run.err, "");
}

TEST_F(CheckCommand, TheGentleExampleFitsItsPatient) {
  const Outcome run = dorsa({"check", "examples/gentle-mobilisation.dorsa", "--patient",
                             "examples/patients/p-0001.toml"});
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("gentle-mobilisation.dorsa: ok"), std::string::npos);
}

TEST_F(CheckCommand, WarningsAreAllowed) {
  const std::string path = write("w.dorsa", "therapy \"w\"\nflexion 20 deg in 10 s\n");
  const Outcome run = dorsa({"check", path});
  EXPECT_EQ(run.status, 0);
  EXPECT_EQ(run.out, path + ": ok, 1 segment, 0:10 (10.0 s), peak speed 6.02 deg/s, 1 warning\n");
  EXPECT_EQ(run.err, path +
                         ":2:1: warning: the therapy ends at flexion 20°, not at neutral; end it "
                         "with e.g. `neutral in 7 s`\nflexion 20 deg in 10 s\n^" +
                         std::string(21, '~') + "\n");
}

TEST_F(CheckCommand, ErrorsExitWithOneAndValidFilesAreStillSummarised) {
  const std::string bad = write("bad.dorsa", "therapy \"b\"\nflexon 40 deg in 16 s\n");
  const Outcome run = dorsa({"check", bad, "examples/torso-rotation.dorsa"});
  EXPECT_EQ(run.status, 1);
  EXPECT_EQ(run.err,
            bad +
                ":2:1: error: unknown word `flexon`; did you mean `flexion`?\nflexon 40 deg "
                "in 16 s\n^~~~~~\n");
  EXPECT_NE(run.out.find("examples/torso-rotation.dorsa: ok"), std::string::npos);
  EXPECT_EQ(run.out.find("bad.dorsa"), std::string::npos);
}

TEST_F(CheckCommand, TheKinematicMapComesFromTheModelsOrKinematics) {
  // The models folder's pad-keeping map by default; --linear --kinematics names a linear map;
  // --models another folder.
  const std::string map = (fs::path(DORSA_SOURCE_DIR) / "models/kinematic-map.toml").string();
  const Outcome named =
      dorsa({"check", "--linear", "--kinematics", map, "examples/flexion-program.dorsa"});
  EXPECT_EQ(named.status, 0) << named.err;
  const Outcome alone = dorsa({"check", "--kinematics", map, "examples/flexion-program.dorsa"});
  EXPECT_EQ(alone.status, 2) << "--kinematics names a linear map: it needs --linear";
  const Outcome broken = dorsa({"check", "--linear", "--kinematics",
                                write("broken.toml", "not = [valid"), "examples/warm-up.dorsa"});
  EXPECT_EQ(broken.status, 1);
  EXPECT_NE(broken.err.find("broken.toml:1:"), std::string::npos) << broken.err;
  EXPECT_EQ(broken.out, "");
  const Outcome missing = dorsa({"--models", dir_.string(), "check", "examples/warm-up.dorsa"});
  EXPECT_EQ(missing.status, 2);
  EXPECT_EQ(missing.err, "dorsa: cannot read '" + (dir_ / "kinematic-map.toml").string() +
                             "': No such file or directory\n");
}

TEST_F(CheckCommand, UnreadableFilesExitWithTwo) {
  const Outcome missing = dorsa({"check", "no-such-script.dorsa"});
  EXPECT_EQ(missing.status, 2);
  EXPECT_EQ(missing.err, "dorsa: cannot read 'no-such-script.dorsa': No such file or directory\n");
  const Outcome directory = dorsa({"check", dir_.string()});
  EXPECT_EQ(directory.status, 2);
  EXPECT_EQ(directory.err, "dorsa: cannot read '" + dir_.string() + "': Is a directory\n");
  const std::string locked = write("locked.dorsa", "hold 1 s\n");
  chmod(locked.c_str(), 0);
  if (access(locked.c_str(), R_OK) != 0) {  // root reads anything
    const Outcome denied = dorsa({"check", locked});
    EXPECT_EQ(denied.status, 2);
    EXPECT_NE(denied.err.find("Permission denied"), std::string::npos);
  }
  // An unreadable file among valid ones: the others are still checked.
  const Outcome mixed = dorsa({"check", "examples/warm-up.dorsa", "missing.dorsa"});
  EXPECT_EQ(mixed.status, 2);
  EXPECT_NE(mixed.out.find("examples/warm-up.dorsa: ok"), std::string::npos);
}

TEST_F(CheckCommand, TooLargeFilesAreRefused) {
  const std::string path = dir_ / "huge.dorsa";
  {
    std::ofstream out(path, std::ios::binary);
    out.seekp((17 << 20) - 1);
    out.put('\n');
  }
  const Outcome run = dorsa({"check", path});
  EXPECT_EQ(run.status, 2);
  EXPECT_EQ(run.err, "dorsa: cannot read '" + path +
                         "': the file is too large (17 MiB); at most 16 MiB are read\n");
}

TEST_F(CheckCommand, PatientProfileProblems) {
  const Outcome missing = dorsa({"check", "examples/warm-up.dorsa", "--patient", "nobody.toml"});
  EXPECT_EQ(missing.status, 2);
  EXPECT_EQ(missing.err, "dorsa: cannot read 'nobody.toml': No such file or directory\n");
  const std::string broken = write("broken.toml", "id = \"p1\"\nspeed_limit = 4\n");
  const Outcome invalid = dorsa({"check", "examples/warm-up.dorsa", "--patient", broken});
  EXPECT_EQ(invalid.status, 1);
  EXPECT_EQ(invalid.out, "");
  EXPECT_EQ(invalid.err, broken +
                             ":2:1: error: unknown key `speed_limit`; did you mean "
                             "`speed_limit_deg_s`?\nspeed_limit = 4\n^~~~~~~~~~~\n");
  const std::string slow = write("slow.toml", "id = \"p2\"\nspeed_limit_deg_s = 2\n");
  const Outcome too_fast = dorsa({"check", "examples/warm-up.dorsa", "--patient", slow});
  EXPECT_EQ(too_fast.status, 1);
  EXPECT_NE(too_fast.err.find("above this patient's speed limit of 2 deg/s (patient profile '" +
                              slow + "')"),
            std::string::npos);
}

TEST_F(CheckCommand, UsageErrorsExitWithTwo) {
  EXPECT_EQ(dorsa({"check"}).status, 2);
  EXPECT_EQ(dorsa({"check", "--no-such-option", "x.dorsa"}).status, 2);
  EXPECT_EQ(dorsa({"check", "examples/warm-up.dorsa", "--patient"}).status, 2);
  const Outcome help = dorsa({"check", "--help"});
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("--patient"), std::string::npos);
  EXPECT_NE(help.out.find("Exit status"), std::string::npos);
}

TEST_F(CheckCommand, GarbageGivesDiagnosticsNotACrash) {
  std::string garbage;
  for (int i = 0; i < 200000; ++i)
    garbage += static_cast<char>((i * 7919 + 13) % 251 + 1);
  const Outcome run = dorsa({"check", write("garbage.dorsa", garbage)});
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.err.find("error:"), std::string::npos);
  std::string deep;
  for (int i = 0; i < 100000; ++i)
    deep += "repeat 2 {";
  const Outcome nested = dorsa({"check", write("deep.dorsa", deep)});
  EXPECT_EQ(nested.status, 1);
  EXPECT_NE(nested.err.find("blocks nested deeper than 32 levels"), std::string::npos);
}

}  // namespace
