// The link end to end, both processes real: `dorsa master-sim` on a real pseudo-terminal and
// `dorsa run --device` on its link, with the emulator's faults. Each therapy lasts about 6 s in
// real time.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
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
  void start_master(std::vector<std::string> faults = {}, const std::string& body = "medium") {
    std::vector<std::string> argv{DORSA_EXECUTABLE, "master-sim", "--link", link_.string(),
                                  "--body",         body,         "--seed", "3"};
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

  /// `dorsa run` of the fixture's script on the link, recording under the fixture's folder.
  std::vector<std::string> run_argv(std::vector<std::string> extra = {}) const {
    std::vector<std::string> argv{DORSA_EXECUTABLE,
                                  "run",
                                  script_.string(),
                                  "--device",
                                  link_.string(),
                                  "--sessions",
                                  (dir_ / "sessions").string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return argv;
  }

  ProcessResult run_device(std::vector<std::string> extra = {}) {
    Process p(run_argv(std::move(extra)), dir_ / "run");
    const int status = p.wait();
    ended_at_ = Clock::now();
    return {status, p.out(), p.err()};
  }

  nlohmann::json manifest_of(const ProcessResult& r) const {
    return read_json(fs::path(last_line(r.out)) / "manifest.json");
  }

  std::vector<nlohmann::json> events_of(const ProcessResult& r) const {
    std::ifstream in(fs::path(last_line(r.out)) / "events.jsonl");
    std::vector<nlohmann::json> events;
    for (std::string line; std::getline(in, line);)
      events.push_back(nlohmann::json::parse(line));
    return events;
  }

  std::vector<std::string> event_kinds(const ProcessResult& r) const {
    std::vector<std::string> kinds;
    for (const nlohmann::json& e : events_of(r))
      kinds.push_back(e.value("kind", ""));
    return kinds;
  }

  /// The session's telemetry through `dorsa export --csv`: the header's names, then the rows.
  std::pair<std::vector<std::string>, std::vector<std::vector<double>>> telemetry_of(
      const ProcessResult& r) {
    const fs::path csv = dir_ / "telemetry.csv";
    Process p({DORSA_EXECUTABLE, "export", last_line(r.out), "--csv", csv.string()}, dir_ / "run");
    EXPECT_EQ(p.wait(), 0) << p.err();
    std::ifstream in(csv);
    std::pair<std::vector<std::string>, std::vector<std::vector<double>>> table;
    std::string line;
    std::getline(in, line);
    std::stringstream header(line);
    for (std::string name; std::getline(header, name, ',');)
      table.first.push_back(name);
    while (std::getline(in, line)) {
      std::stringstream row(line);
      std::vector<double>& values = table.second.emplace_back();
      for (std::string v; std::getline(row, v, ',');)
        values.push_back(std::stod(v));
    }
    return table;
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
  Process run(run_argv(), dir_ / "run");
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
  Process run(run_argv(), dir_ / "run");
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

// The master keeps its orthosis between sessions: the first, stopped by the operator (SIGTERM, a
// controlled stop) near the flexion's peak, leaves it off the plan's start; the second ramps from
// the measured posture to the start (the start ramp, docs/safety.md) and completes, where a start
// on the plan's first reference would step the tracking and speed rules.
TEST_F(Link, ASecondSessionAfterAStopMidMovementRampsToTheStartAndCompletes) {
  start_master();
  {
    Process first(run_argv(), dir_ / "run");
    ASSERT_TRUE(master_->wait_for_output("started", std::chrono::seconds(20))) << master_->out();
    std::this_thread::sleep_for(std::chrono::milliseconds(3300));
    first.signal(SIGTERM);
    ASSERT_EQ(first.wait(), 3) << first.out() << first.err();
  }
  const ProcessResult r = run_device();
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const nlohmann::json m = manifest_of(r);
  EXPECT_EQ(m.at("outcome"), "completed") << m.dump(2);
  const std::vector<nlohmann::json> events = events_of(r);
  nlohmann::json ramp;
  for (const nlohmann::json& e : events) {
    EXPECT_NE(e.at("kind"), "safety_stop") << e.dump();
    if (e.at("kind") == "start_ramp") ramp = e;
  }
  ASSERT_FALSE(ramp.is_null()) << "no start_ramp event in the second session";
  EXPECT_EQ(ramp.at("t").get<double>(), 0.0);
  const double distance_deg = ramp.at("details").at("distance_deg").get<double>();
  EXPECT_GT(distance_deg, 1.0) << ramp.dump();  // beyond the tolerance of models/safety.toml

  // The telemetry: the ramp's ticks (mode `starting`) begin at the measured posture and end on
  // the plan's start (neutral: every joint at 0), tracked by the master's controllers.
  // Not a structured binding: a lambda may not capture one before clang 16.
  const auto telemetry = telemetry_of(r);
  const auto& names = telemetry.first;
  const auto& rows = telemetry.second;
  const auto column = [&names](const std::string& name) {
    const auto at = std::find(names.begin(), names.end(), name);
    EXPECT_NE(at, names.end()) << name;
    return static_cast<std::size_t>(at - names.begin());
  };
  const std::size_t mode = column("mode");
  constexpr double kStarting = 7.0;  // LoopMode::starting's code (dsl/plan/loop_mode.hpp)
  std::vector<std::size_t> ref, meas;
  for (const char* joint :
       {"theta11", "theta12", "theta13", "theta21", "theta22", "theta23", "theta31", "theta32",
        "theta33", "theta41", "theta42", "theta43", "theta51", "theta52", "theta53", "theta61",
        "theta62", "theta63", "alpha1",  "alpha2",  "alpha3",  "alpha4",  "alpha5"}) {
    ref.push_back(column(std::string("ref_") + joint + "_deg"));
    meas.push_back(column(std::string("meas_") + joint + "_deg"));
  }
  ASSERT_FALSE(rows.empty());
  ASSERT_EQ(rows.front()[mode], kStarting);
  std::size_t end = 0;
  double worst_deg = 0.0, first_gap_deg = 0.0, end_deg = 0.0;
  while (end < rows.size() && rows[end][mode] == kStarting) {
    for (std::size_t j = 0; j < ref.size(); ++j)
      worst_deg = std::max(worst_deg, std::abs(rows[end][ref[j]] - rows[end][meas[j]]));
    ++end;
  }
  ASSERT_LT(end, rows.size());
  for (std::size_t j = 0; j < ref.size(); ++j) {
    first_gap_deg = std::max(first_gap_deg, std::abs(rows[0][ref[j]] - rows[0][meas[j]]));
    end_deg = std::max(end_deg, std::abs(rows[end - 1][ref[j]]));
  }
  const double duration_s = static_cast<double>(end) * 0.01;
  std::fprintf(stderr,
               "second session: start ramp of %.2f deg over %.2f s (%s), worst tracking error "
               "during it %.3f deg\n",
               distance_deg, duration_s, ramp.at("message").get<std::string>().c_str(), worst_deg);
  // Each tick's row pairs the measurement with the reference the master answered: the first is
  // the measured posture itself (held by the master), up to the float the record keeps.
  EXPECT_LT(first_gap_deg, 0.05);
  EXPECT_LT(end_deg, 0.01);
  EXPECT_NEAR(duration_s, ramp.at("details").at("duration_s").get<double>(), 0.05);
  EXPECT_LT(worst_deg, 2.5);  // half the supervisor's tracking bound
  stop_master();
}

// Eq. 4's yield over the link (issue 8): the firm dummy resists a 20° flexion beyond the 20 N
// limit's yield threshold; the reference gives way, the yield ends, and the therapy completes,
// as it does on --sim with the same script and body.
TEST_F(Link, TheForceYieldOfEq4WorksOverTheLink) {
  std::ofstream(script_) << "therapy \"yield over the link\"\nforce limit 20 N\n"
                            "flexion 20 deg in 7 s\nhold 1 s\nneutral in 7 s\n";
  start_master({}, "firm");
  const ProcessResult r = run_device();
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_EQ(manifest_of(r).at("outcome"), "completed");
  const std::vector<std::string> kinds = event_kinds(r);
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), "force_yield"), kinds.end());
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), "force_yield_end"), kinds.end());
  EXPECT_EQ(std::find(kinds.begin(), kinds.end(), "safety_stop"), kinds.end());
  // The telemetry records the yield's Δ (eq. 4) beside the plan.
  const auto [names, rows] = telemetry_of(r);
  const auto yield = std::find(names.begin(), names.end(), "yield_flexion_deg");
  ASSERT_NE(yield, names.end());
  const std::size_t column = static_cast<std::size_t>(yield - names.begin());
  double most_deg = 0.0;
  for (const std::vector<double>& row : rows)
    most_deg = std::max(most_deg, std::abs(row[column]));
  std::fprintf(stderr, "over the link on the firm dummy: the yield gave way by up to %.2f deg\n",
               most_deg);
  EXPECT_GT(most_deg, 0.1);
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
