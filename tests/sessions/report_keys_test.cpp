// The names other programs read, checked on a real session of the real binary: every report has
// exactly the keys of sessions/report_keys.hpp, counts every event kind, and scripts/results.py
// finds every key it reads (and knows every outcome and event kind it names).
#include "sessions/report_keys.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "dsl/plan/event_kind.hpp"
#include "dsl/plan/outcome.hpp"
#include "sessions/columns.hpp"
#include "tests/support/process.hpp"

namespace dorsa::sessions {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::last_line;
using testing::Process;
using testing::ProcessResult;
using testing::run_process;

template <class Table>
std::string names_of(const Table& table) {
  std::string out;
  for (const auto& row : table)
    out += (out.empty() ? "" : ",") + std::string{row.name};
  return out;
}

class ReportKeys : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("dorsa-report-keys-" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    std::ofstream(*dir_ / "therapy.dorsa")
        << "therapy \"keys\"\nflexion 10 deg in 4 s\nhold 4 s\nneutral in 4 s\n";
    // Stopped by the operator part way, so that the report has an end_reason too.
    Process p({DORSA_BINARY, "run", (*dir_ / "therapy.dorsa").string(), "--sim", "--realtime",
               "--sessions", (*dir_ / "sessions").string()},
              *dir_);
    if (!p.wait_for_output("segments", std::chrono::seconds(30))) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    p.signal(SIGINT);
    run_status_ = p.wait();
    folder_ = new fs::path(last_line(p.out()));
    const ProcessResult r =
        run_process({DORSA_BINARY, "report", folder_->string(), "--json"}, *dir_);
    report_ = new json(json::parse(r.out, nullptr, false));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete folder_;
    delete report_;
  }

  /// scripts/results.py --check-report on `report`.
  static ProcessResult check(const json& report, const std::string& name) {
    const fs::path file = *dir_ / name;
    std::ofstream(file) << report.dump(2);
    return run_process(
        {DORSA_PYTHON, DORSA_SOURCE_DIR "/scripts/results.py", "--check-report", file.string(),
         "--outcomes", names_of(kOutcomes), "--events", names_of(kEventKinds)},
        *dir_);
  }

  static inline fs::path* dir_ = nullptr;
  static inline fs::path* folder_ = nullptr;
  static inline json* report_ = nullptr;
  static inline int run_status_ = -1;
};

TEST(StandardColumns, EveryGroupHasItsSlotsAndEveryColumnIsFound) {
  const Schema schema{standard_columns({.simulation_truth = true, .shear_cells = true})};
  // docs/sessions.md: 4 + 5 per joint + 6 pads + 3 axes planned + 5 terms of the law + the
  // identification's 3 per axis (posture, stiffness, damping) + 3 axes of the force yield, with
  // three-axis cells 2 × 6 shear channels, and with the truth 2 per joint + 6 + 3.
  EXPECT_EQ(schema.size(), 4 + 5 * kJointCount + kPadCount + kTrunkAxisCount + kControlTermCount +
                               3 * kTrunkAxisCount + kTrunkAxisCount + 2 * kPadCount +
                               2 * kJointCount + kPadCount + kTrunkAxisCount);
  EXPECT_EQ(standard_columns().size(), 4 + 5 * kJointCount + kPadCount + kTrunkAxisCount +
                                           kControlTermCount + 3 * kTrunkAxisCount +
                                           kTrunkAxisCount);
  EXPECT_EQ(standard_columns({.shear_cells = true}).size(),
            standard_columns().size() + 2 * kPadCount);
  const StandardColumnIds ids = StandardColumnIds::resolve(schema);
  std::set<std::size_t> found;
  for (const StandardColumnInfo& group : kStandardColumns) {
    ASSERT_EQ(ids.of(group.value).size(), span_size(group.span)) << group.name;
    for (const auto& id : ids.of(group.value)) {
      ASSERT_TRUE(id.has_value()) << group.name;
      EXPECT_EQ(schema.columns()[*id].type, group.type);
      EXPECT_EQ(schema.columns()[*id].unit, group.unit);
      found.insert(*id);
    }
  }
  EXPECT_EQ(found.size(), schema.size()) << "every column belongs to one group";
  // The stored order, joint by joint (files written before the table read the same).
  EXPECT_EQ(schema.columns()[4].name, "ref_theta11_deg");
  EXPECT_EQ(schema.columns()[5].name, "ref_vel_theta11_deg_s");
  EXPECT_EQ(schema.columns()[9].name, "ref_theta12_deg");
  EXPECT_EQ(*ids.pad_N[2], schema.find("pad3_N"));
  EXPECT_EQ(*ids.trunk_deg[1], schema.find("trunk_side_flexion_deg"));
  EXPECT_EQ(*ids.term_duty[static_cast<std::size_t>(ControlTerm::sliding)],
            schema.find("term_sliding_duty"));
}

TEST_F(ReportKeys, EveryReportHasExactlyTheDeclaredKeys) {
  ASSERT_EQ(run_status_, exit_status(Outcome::stopped));
  ASSERT_TRUE(report_ && report_->is_object());
  std::set<std::string> expected, actual;
  for (std::string_view k : kReportKeys)
    if (k != key::interrupted) expected.emplace(k);
  for (std::string_view k : kMetricKeys)
    expected.emplace(k);
  for (const auto& [k, v] : report_->items())
    actual.insert(k);
  EXPECT_EQ(actual, expected);
  EXPECT_EQ((*report_)["schema_version"], kReportSchemaVersion);
  EXPECT_EQ((*report_)["outcome"], outcome_name(Outcome::stopped));
  EXPECT_EQ((*report_)["end_reason"]["kind"], event_name(EventKind::stop));
  for (const EventKindInfo& kind : kEventKinds)
    EXPECT_TRUE((*report_)["event_counts"].contains(std::string{kind.name})) << kind.name;
  EXPECT_GE((*report_)["event_counts"]["segment"].get<int>(), 1);
}

TEST_F(ReportKeys, TheManifestKeepsTheCompactFigures) {
  ASSERT_TRUE(folder_);
  std::ifstream in(*folder_ / "manifest.json");
  const json manifest = json::parse(in, nullptr, false);
  std::set<std::string> expected, actual;
  for (std::string_view k : kCompactMetricKeys)
    expected.emplace(k);
  for (const auto& [k, v] : manifest["metrics"].items())
    actual.insert(k);
  EXPECT_EQ(actual, expected);
  EXPECT_EQ(manifest["metrics"]["samples"], (*report_)["samples"]);
}

TEST_F(ReportKeys, TheClinicalFiguresHaveExactlyTheDeclaredKeys) {
  ASSERT_TRUE(report_ && report_->is_object() && folder_);
  // The report's `clinical`: every clinical key (the script checks again, so no plan_problem).
  std::set<std::string> expected, actual;
  for (std::string_view k : kClinicalKeys)
    if (k != key::plan_problem) expected.emplace(k);
  for (const auto& [k, v] : (*report_)["clinical"].items())
    actual.insert(k);
  EXPECT_EQ(actual, expected);
  EXPECT_EQ((*report_)["clinical"]["plan_known"], true);
  EXPECT_TRUE((*report_)["patient_name"].is_null()) << "no registered patient";
  // The manifest's `clinical`: the range figures alone, the same as the report's.
  std::ifstream in(*folder_ / "manifest.json");
  const json manifest = json::parse(in, nullptr, false);
  std::set<std::string> range_expected, range_actual;
  for (std::string_view k : kRangeKeys)
    range_expected.emplace(k);
  for (const auto& [k, v] : manifest["clinical"].items())
    range_actual.insert(k);
  EXPECT_EQ(range_actual, range_expected);
  EXPECT_EQ(manifest["clinical"]["range_of_motion"], (*report_)["clinical"]["range_of_motion"]);
}

TEST_F(ReportKeys, ResultsPyFindsEveryKeyItReads) {
  ASSERT_TRUE(report_ && report_->is_object());
  const ProcessResult r = check(*report_, "report.json");
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("0 problems"), std::string::npos) << r.out;
}

TEST_F(ReportKeys, ResultsPyRefusesAReportItCannotRead) {
  ASSERT_TRUE(report_ && report_->is_object());
  json renamed = *report_;
  renamed.erase("pauses");
  renamed["end_reason"].erase("message");
  ProcessResult r = check(renamed, "renamed.json");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("reads pauses"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("reads end_reason.message"), std::string::npos) << r.err;

  json newer = *report_;
  newer["schema_version"] = kReportSchemaVersion + 1;
  r = check(newer, "newer.json");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("schema_version"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace dorsa::sessions
