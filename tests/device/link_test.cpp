// The link end to end, both processes real: `dorsa master-sim` on a real pseudo-terminal and
// `dorsa run --device` on its link, with the emulator's faults. Each therapy lasts about 6 s in
// real time.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/process.hpp"

namespace dorsa {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using testing::last_line;
using testing::Process;
using testing::ProcessResult;

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in, nullptr, false);
}

class Link : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("dorsa-link-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "master");
    fs::create_directories(dir_ / "run");
    link_ = dir_ / "ttyDORSA";
    script_ = dir_ / "short.dorsa";
    std::ofstream(script_) << "therapy \"link check\"\nflexion 10 deg in 3.5 s\nneutral in 3.5 s\n";
  }
  void TearDown() override {
    master_.reset();
    fs::remove_all(dir_);
  }

  /// Starts the emulator with extra options and waits for its link.
  void start_master(std::vector<std::string> faults = {}) {
    std::vector<std::string> argv{DORSA_EXECUTABLE, "master-sim", "--link", link_.string(),
                                  "--body",         "medium",     "--seed", "3"};
    argv.insert(argv.end(), faults.begin(), faults.end());
    master_ = std::make_unique<Process>(argv, dir_ / "master");
    ASSERT_TRUE(master_->wait_for_output("listening", std::chrono::seconds(20)))
        << master_->out() << master_->err();
    ASSERT_TRUE(fs::is_symlink(link_));
  }

  /// Ends the emulator as an operator would (SIGTERM); its link must be gone after.
  void stop_master() {
    master_->signal(SIGTERM);
    EXPECT_EQ(master_->wait(), 0) << master_->err();
    EXPECT_FALSE(fs::exists(fs::symlink_status(link_))) << "the link outlived master-sim";
  }

  ProcessResult run_device(std::vector<std::string> extra = {}) {
    std::vector<std::string> argv{DORSA_EXECUTABLE,
                                  "run",
                                  script_.string(),
                                  "--device",
                                  link_.string(),
                                  "--sessions",
                                  (dir_ / "sessions").string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    Process p(argv, dir_ / "run");
    const int status = p.wait();
    ended_at_ = Clock::now();
    return {status, p.out(), p.err()};
  }

  nlohmann::json manifest_of(const ProcessResult& r) const {
    return read_json(fs::path(last_line(r.out)) / "manifest.json");
  }

  std::vector<std::string> event_kinds(const ProcessResult& r) const {
    std::ifstream in(fs::path(last_line(r.out)) / "events.jsonl");
    std::vector<std::string> kinds;
    for (std::string line; std::getline(in, line);)
      kinds.push_back(nlohmann::json::parse(line).value("kind", ""));
    return kinds;
  }

  fs::path dir_, link_, script_;
  std::unique_ptr<Process> master_;
  Clock::time_point ended_at_;
};

const nlohmann::json& link_of(const nlohmann::json& manifest) {
  return manifest.at("summary").at("device").at("link");
}

TEST_F(Link, ATherapyOverACleanLinkCompletesAndRecordsTheDevice) {
  start_master();
  const ProcessResult r = run_device();
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("master firmware 1, protocol 1"), std::string::npos) << r.out;
  const nlohmann::json m = manifest_of(r);
  EXPECT_EQ(m.at("outcome"), "completed") << m.dump(2);
  EXPECT_EQ(m.at("plant").at("kind"), "device");
  EXPECT_EQ(m.at("summary").at("device").at("protocol_version"), 1);
  EXPECT_EQ(m.at("summary").at("device").at("path"), link_.string());
  EXPECT_EQ(m.at("summary").at("device").at("baud"), 115200);
  const nlohmann::json& link = link_of(m);
  EXPECT_GT(link.at("telemetry_frames").get<int>(), 550) << link.dump();
  EXPECT_EQ(link.at("crc_errors"), 0) << link.dump();
  EXPECT_EQ(link.at("malformed_frames"), 0) << link.dump();
  // The master's controllers track: the reference answered, not the one just sent.
  ASSERT_TRUE(m.at("metrics").at("max_abs_error_deg").is_number()) << m.at("metrics").dump();
  EXPECT_LT(m.at("metrics").at("max_abs_error_deg").get<double>(), 1.0) << m.at("metrics").dump();
  // The loop's real-time pace, with percentiles.
  const nlohmann::json& pace = m.at("summary").at("pace");
  EXPECT_TRUE(pace.at("realtime").get<bool>());
  EXPECT_LE(pace.at("p50_jitter_s").get<double>(), pace.at("p99_jitter_s").get<double>());
  EXPECT_LE(pace.at("p99_jitter_s").get<double>(), pace.at("max_jitter_s").get<double>() + 1e-12);
  EXPECT_NE(master_->out().find("configured: controller twisting"), std::string::npos);
  stop_master();

  // The clinician's range on the orthosis: its measured column (no trunk sensor), said so.
  Process report({DORSA_EXECUTABLE, "report", last_line(r.out), "--json"}, dir_ / "run");
  ASSERT_EQ(report.wait(), 0) << report.err();
  const nlohmann::json clinical = nlohmann::json::parse(report.out()).at("clinical");
  EXPECT_EQ(clinical.at("reached_by"), "orthosis") << clinical.dump(2);
  const nlohmann::json& flexion = clinical.at("range_of_motion").at("flexion");
  EXPECT_NEAR(flexion.at("planned_deg").get<double>(), 10.0, 1e-3) << flexion.dump();
  EXPECT_NEAR(flexion.at("achieved_deg").get<double>(), 10.0, 0.5) << flexion.dump();
}

TEST_F(Link, GarbageBeforeAndBetweenFramesIsSkipped) {
  start_master({"--garbage", "0.1"});
  const ProcessResult r = run_device();
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const nlohmann::json link = link_of(manifest_of(r));
  EXPECT_GT(link.at("resyncs").get<int>(), 20) << link.dump();
  EXPECT_GT(link.at("discarded_bytes").get<int>(), 100) << link.dump();
  stop_master();
}

TEST_F(Link, OnePercentOfBytesCorruptedIsCountedAndRiddenThrough) {
  start_master({"--corrupt", "0.01"});
  const ProcessResult r = run_device();
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const nlohmann::json m = manifest_of(r);
  const nlohmann::json& link = link_of(m);
  // About half the 73-byte telemetry frames carry a flipped bit: each is dropped and counted.
  EXPECT_GT(link.at("crc_errors").get<int>() + link.at("malformed_frames").get<int>(), 100)
      << link.dump();
  EXPECT_GT(link.at("gaps").get<int>(), 50) << link.dump();
  EXPECT_EQ(m.at("outcome"), "completed");
  stop_master();
}

TEST_F(Link, FivePercentOfFramesDroppedAreGapsNotFaults) {
  start_master({"--drop", "0.05"});
  const ProcessResult r = run_device();
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const nlohmann::json link = link_of(manifest_of(r));
  EXPECT_GT(link.at("gaps").get<int>(), 10) << link.dump();
  EXPECT_EQ(link.at("crc_errors"), 0);
  stop_master();
}

TEST_F(Link, AStallShorterThanTheWatchdogIsRiddenThrough) {
  start_master({"--stall", "200@2"});
  const ProcessResult r = run_device();
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const nlohmann::json link = link_of(manifest_of(r));
  // The stall happened (a loaded machine may stretch it: what matters is that nothing stopped).
  EXPECT_GE(link.at("longest_silence_s").get<double>(), 0.19) << link.dump();
  EXPECT_EQ(master_->out().find("watchdog: no reference"), std::string::npos) << master_->out();
  stop_master();
}

TEST_F(Link, ALongerSilenceStopsBothSides) {
  start_master({"--stall", "800@2"});
  const ProcessResult r = run_device();
  EXPECT_EQ(r.status, 6) << r.out << r.err;
  const nlohmann::json m = manifest_of(r);
  EXPECT_EQ(m.at("outcome"), "link_lost") << m.dump(2);
  // The master's own watchdog brought the orthosis to rest and holds it.
  EXPECT_TRUE(master_->wait_for_output("watchdog: no reference", std::chrono::seconds(2)))
      << master_->out();
  stop_master();
}

TEST_F(Link, TheMasterVanishingEndsTheSessionAsLinkLostWithItsTelemetryOnDisk) {
  start_master({"--vanish-at", "2"});
  const ProcessResult r = run_device();
  EXPECT_EQ(r.status, 6) << r.out << r.err;
  EXPECT_EQ(master_->wait(), 0);
  EXPECT_FALSE(fs::exists(fs::symlink_status(link_)));
  const nlohmann::json m = manifest_of(r);
  EXPECT_EQ(m.at("outcome"), "link_lost") << m.dump(2);
  const std::vector<std::string> kinds = event_kinds(r);
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), "link_lost"), kinds.end());
  // Everything received before the loss is on disk: ~2 s of ticks, then the 0.5 s after the cut.
  const auto ticks = m.at("counts").at("written_records").get<int>();
  EXPECT_GE(ticks, 200 + 25) << m.at("counts").dump();
  EXPECT_EQ(m.at("counts").at("dropped_records"), 0);
  EXPECT_LT(m.at("summary").at("plan_time_s").get<double>(), 4.0);
}

TEST_F(Link, DorsaExitsWithinASecondOfTheWatchdog) {
  start_master({"--vanish-at", "1.5"});
  std::vector<std::string> argv{DORSA_EXECUTABLE,
                                "run",
                                script_.string(),
                                "--device",
                                link_.string(),
                                "--sessions",
                                (dir_ / "sessions").string()};
  Process run(argv, dir_ / "run");
  ASSERT_TRUE(master_->wait_for_output("vanishing", std::chrono::seconds(20))) << master_->out();
  const Clock::time_point vanished = Clock::now();
  EXPECT_EQ(run.wait(), 6) << run.out() << run.err();
  const double after_watchdog_s =
      std::chrono::duration<double>(Clock::now() - vanished).count() - 0.25;
  EXPECT_LT(after_watchdog_s, 1.0);
  master_->wait();
}

TEST_F(Link, AMasterSpeakingAnotherVersionIsRefusedBeforeAnythingMoves) {
  start_master({"--version", "2"});
  const ProcessResult r = run_device();
  EXPECT_EQ(r.status, 5) << r.out << r.err;
  EXPECT_NE(r.err.find("protocol version 2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("version 1"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "sessions" / "anonymous")) << "nothing ran, nothing recorded";
  stop_master();
}

TEST_F(Link, AnEmergencyStopReachesTheMasterWithinTwoTicks) {
  start_master();
  std::vector<std::string> argv{DORSA_EXECUTABLE,
                                "run",
                                script_.string(),
                                "--device",
                                link_.string(),
                                "--sessions",
                                (dir_ / "sessions").string()};
  Process run(argv, dir_ / "run");
  ASSERT_TRUE(master_->wait_for_output("started", std::chrono::seconds(20)));
  std::this_thread::sleep_for(std::chrono::seconds(2));
  run.signal(SIGTERM);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  run.signal(SIGTERM);
  EXPECT_EQ(run.wait(), 3) << run.out() << run.err();
  EXPECT_TRUE(master_->wait_for_output("emergency stop (category 0)", std::chrono::seconds(2)))
      << master_->out();
  // From the stop frame to the telemetry that shows the cut: both ways on the line and the
  // master's tick; the bench measures it properly, this only catches a stop that waits.
  const nlohmann::json m = read_json(fs::path(last_line(run.out())) / "manifest.json");
  const nlohmann::json& reaction = link_of(m).at("stop_reaction_s");
  ASSERT_TRUE(reaction.is_number()) << link_of(m).dump();
  EXPECT_LT(reaction.get<double>(), 0.1);
  stop_master();
}

TEST_F(Link, AMissingDeviceOrOneThatIsNotATerminalIsAUsageError) {
  ProcessResult r = run_device();  // no master-sim: no link
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_NE(r.err.find(link_.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no such device"), std::string::npos) << r.err;
  std::ofstream(link_) << "a file";
  r = run_device();
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("not a serial device"), std::string::npos) << r.err;
  r = run_device({"--baud", "1234"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("1234"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace dorsa
