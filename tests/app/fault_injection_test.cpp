// Fault injection end to end (`dorsa run … --sim --fault KIND@SECONDS[:TARGET]`): for every kind,
// the real binary on the MuJoCo plant, the session on disk read back through `dorsa export`.
// Each must be found by the supervisor within the detection time docs/safety.md states, acted
// on in the tick that finds it, bring the orthosis to rest, say why in the event log and the
// manifest, keep every record from before, and exit with the documented status.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/process.hpp"

namespace dorsa {
namespace {

namespace fs = std::filesystem;
using testing::last_line;
using testing::ProcessResult;
using testing::run_process;

constexpr double T = 0.01;
constexpr double kFaultAt_s = 2.0;  // in the first movement, at speed

struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  std::size_t column(const std::string& name) const {
    const auto it = std::find(names.begin(), names.end(), name);
    return static_cast<std::size_t>(it - names.begin());
  }
};

Table read_csv(const std::string& text) {
  Table t;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::istringstream header(line);
  for (std::string cell; std::getline(header, cell, ',');)
    t.names.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');)
      row.push_back(cell.empty() ? std::nan("") : std::strtod(cell.c_str(), nullptr));
    t.rows.push_back(std::move(row));
  }
  return t;
}

class FaultInjection : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("dorsa-fault-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    script_ = (dir_ / "therapy.dorsa").string();
    std::ofstream(script_) << "therapy \"fault\"\nflexion 25 deg in 8 s\nhold 2 s\n"
                              "rotation left 15 deg in 8 s\nneutral in 8 s\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  ProcessResult dorsa(std::vector<std::string> args) const {
    args.insert(args.begin(), DORSA_EXECUTABLE);
    return run_process(args, dir_);
  }

  struct Outcome {
    int status = -1;
    nlohmann::json summary;
    std::vector<nlohmann::json> events;
    Table telemetry;
    std::string err;
  };

  /// `fault` empty: a healthy run.
  Outcome run_with(const std::string& fault, const std::string& body,
                   const std::string& models = "", const std::string& script = "",
                   const std::vector<std::string>& extra = {}) const {
    Outcome o;
    std::vector<std::string> args;
    if (!models.empty()) args = {"--models", models};
    for (const std::string& a :
         {std::string("run"), script.empty() ? script_ : script, std::string("--sim"),
          std::string("--body"), body, std::string("--sessions"), (dir_ / "sessions").string()})
      args.push_back(a);
    if (!fault.empty()) args.insert(args.end(), {"--fault", fault});
    args.insert(args.end(), extra.begin(), extra.end());
    const ProcessResult r = dorsa(args);
    o.status = r.status;
    o.err = r.err;
    const fs::path folder = last_line(r.out);
    std::ifstream manifest(folder / "manifest.json");
    o.summary = nlohmann::json::parse(manifest, nullptr, false)["summary"];
    std::ifstream log(folder / "events.jsonl");
    for (std::string line; std::getline(log, line);)
      o.events.push_back(nlohmann::json::parse(line, nullptr, false));
    const ProcessResult csv = dorsa({"export", folder.string(), "--csv", "-"});
    o.telemetry = read_csv(csv.out);
    return o;
  }

  /// Everything every fault must show; returns the detection time.
  double expect_handled(const Outcome& o, int status, const std::string& reason,
                        double detect_within_s, bool comes_to_rest = true) const {
    EXPECT_EQ(o.status, status) << o.err;
    EXPECT_EQ(o.summary.value("stop_reason", ""), reason) << o.summary.dump(2);
    const double decided = o.summary.value("stop_decided_s", -1.0);
    const double detection = decided - kFaultAt_s;
    EXPECT_GE(detection, 0.0);
    EXPECT_LE(detection, detect_within_s) << reason;
    // The event log says why, with the values, in the tick it was decided.
    const std::string kind = status == 5 ? "fault" : "safety_stop";
    bool said = false;
    for (const auto& e : o.events)
      if (e.value("kind", "") == kind &&
          e.value("message", "").find("(" + reason + ")") != std::string::npos &&
          std::abs(e.value("t", -1.0) - decided) < T / 2)
        said = true;
    EXPECT_TRUE(said) << "no " << kind << " event for " << reason;

    // Nothing lost: one record a tick, from 0 to the end, no gap.
    const Table& t = o.telemetry;
    const std::size_t time = t.column("t_s");
    const std::size_t mode = t.column("mode");
    EXPECT_GT(t.rows.size(), static_cast<std::size_t>(decided / T));
    for (std::size_t k = 0; k < t.rows.size(); ++k)
      EXPECT_NEAR(t.rows[k][time], static_cast<double>(k) * T, 1e-6) << "row " << k;
    // Acted on at once: category 0 cuts the drive in the deciding tick, category 1 decelerates
    // from it and cuts the drive by protective_stop_s + protective_hold_s (1 s).
    const double power_off = o.summary.value("power_off_s", -1.0);
    if (status == 5) {
      EXPECT_NEAR(power_off, decided, T / 2);
    } else {
      EXPECT_GT(power_off, decided);
      EXPECT_LE(power_off, decided + 1.0 + 3 * T);
    }
    for (const auto& row : t.rows) {
      const double at = row[time];
      if (at < decided - T / 2) continue;
      if (at >= power_off - T / 2) {
        EXPECT_EQ(row[mode], 3.0) << "t = " << at;
        for (std::size_t j = 0; j < t.names.size(); ++j) {
          if (t.names[j].rfind("duty_", 0) == 0) {
            EXPECT_EQ(row[j], 0.0) << t.names[j] << " at " << at;
          }
        }
      } else {
        EXPECT_EQ(row[mode], 2.0) << "t = " << at;  // stopping
      }
    }
    // At rest: category 0, the true joint speeds at the end of the record (the windings brake
    // it); category 1, when power is removed after the hold. (After that a body still in spasm,
    // or an arm whose pad came off, moves the unpowered orthosis: docs/safety.md.)
    const auto& rest =
        status == 5
            ? t.rows.back()
            : t.rows[std::min(t.rows.size() - 1, static_cast<std::size_t>(power_off / T) - 1)];
    double last_speed = 0.0;
    for (std::size_t j = 0; j < t.names.size(); ++j)
      if (t.names[j].rfind("true_vel_", 0) == 0)
        last_speed = std::max(last_speed, std::abs(rest[j]));
    if (comes_to_rest) {
      EXPECT_LT(last_speed, status == 5 ? 1.0 : 2.0) << "still moving when it should be at rest";
    }
    std::fprintf(stderr, "%-16s found after %.3f s (%s), power off %.3f s after the fault\n",
                 reason.c_str(), detection, status == 5 ? "category 0" : "category 1",
                 power_off - kFaultAt_s);
    return detection;
  }

  fs::path dir_;
  std::string script_;
};

TEST_F(FaultInjection, ADroppedSensorLinkIsFoundAfterSixTicks) {
  const Outcome o = run_with("sensor-dropout@2", "medium");
  const double found = expect_handled(o, 5, "stale_sensors", 0.07);
  EXPECT_NEAR(found, 6 * T, 1.5 * T);
}

TEST_F(FaultInjection, AStuckPotentiometerIsFoundOnceItsReferenceHasMovedOneDegree) {
  expect_handled(run_with("sensor-stuck@2:alpha1", "medium"), 5, "sensor_stuck", 1.0);
}

TEST_F(FaultInjection, ANoisyPotentiometerIsFoundByItsJumps) {
  expect_handled(run_with("sensor-noise@2:theta12", "medium"), 5, "sensor_jump", 0.1);
}

TEST_F(FaultInjection, ASpasmIsAProtectiveStop) {
  const Outcome o = run_with("spasm@2:flexion", "volunteer1");
  EXPECT_EQ(o.status, 4) << o.err;
  // Not at rest: the body still in spasm drives the held orthosis (13.5 deg/s on one joint at
  // power off, seed 1) — docs/safety.md, "What is not found".
  expect_handled(o, 4, o.summary.value("stop_reason", ""), 1.0, false);
}

// A dead drive (an open winding: no torque, no back-EMF) is carried along by the pads and the
// other 22 joints inside the tracking bound; the drive-response rule finds it once the controller
// asks it for unresponsive_effort (30 %) of its stall torque with the joint still behind, for
// unresponsive_s (1 s). How soon the controller asks that much depends on how hard the movement
// works the joint (docs/safety.md): theta12 carries the shoulder through the flexion (1.3 s
// measured, bound 2 s); alpha2 is barely used by a flexion, so its lag, and the integral that
// answers it, grow slowly (8.3 s measured, bound 10 s).
TEST_F(FaultInjection, ADeadArmDriveIsFoundByItsUnansweredCommand) {
  const Outcome o = run_with("motor-fail@2:theta12", "medium");
  expect_handled(o, 4, "drive_unresponsive", 2.0);
  bool named = false;
  for (const auto& e : o.events)
    if (e.value("kind", "") == "safety_stop" &&
        e.value("message", "").find("theta12's drive does not respond") != std::string::npos)
      named = true;
  EXPECT_TRUE(named) << "the stop must name the dead drive";
}

TEST_F(FaultInjection, ADeadColumnDriveIsFoundByItsUnansweredCommand) {
  const Outcome o = run_with("motor-fail@2:alpha2", "medium");
  expect_handled(o, 4, "drive_unresponsive", 10.0);
  bool named = false;
  for (const auto& e : o.events)
    if (e.value("kind", "") == "safety_stop" &&
        e.value("message", "").find("alpha2's drive does not respond") != std::string::npos)
      named = true;
  EXPECT_TRUE(named) << "the stop must name the dead drive";
}

// The other side of the drive-response rule: the guarding volunteer (x9 stiffness in episodes)
// loads every drive hardest, and the therapy must still complete. The run must contain
// episodes (the truth's pad forces well above the same run's without guarding), or the test
// would prove nothing.
TEST_F(FaultInjection, AHealthyRunWithAGuardingVolunteerIsNoDeadDrive) {
  const std::string script = (dir_ / "healthy.dorsa").string();
  std::ofstream(script) << "therapy \"healthy\"\nrepeat 2 {\n  flexion 30 deg in 10 s\n"
                           "  hold 3 s\n  neutral in 10 s\n  rotation right 15 deg in 10 s\n"
                           "  neutral in 10 s\n}\n";
  const Outcome o = run_with("", "volunteer3", "", script);
  EXPECT_EQ(o.status, 0) << o.err << o.summary.dump(2);
  EXPECT_EQ(o.summary.value("stop_reason", "none"), "none") << o.summary.dump(2);
  const auto strongest_pad_N = [](const Table& t) {
    double most = 0.0;
    for (std::size_t c = 0; c < t.names.size(); ++c)
      if (t.names[c].rfind("true_pad", 0) == 0)
        for (const auto& row : t.rows)
          most = std::max(most, std::abs(row[c]));
    return most;
  };
  const Outcome calm = run_with("", "volunteer3", "", script, {"--no-guarding"});
  EXPECT_EQ(calm.status, 0) << calm.err;
  EXPECT_GT(strongest_pad_N(o.telemetry), 1.3 * strongest_pad_N(calm.telemetry))
      << "no guarding episode in the run";
  std::fprintf(stderr, "strongest pad %.1f N guarding, %.1f N without\n",
               strongest_pad_N(o.telemetry), strongest_pad_N(calm.telemetry));
}

TEST_F(FaultInjection, APadThatComesOffIsFoundAsLostContactWhereThatRuleIsOn) {
  // The contact rule is off in the shipped settings (docs/safety.md: a pulled pad reads like a
  // detached one); a clinic with tight straps turns it on.
  const fs::path models = dir_ / "models";
  fs::copy(fs::path(DORSA_SOURCE_DIR) / "models", models, fs::copy_options::recursive);
  {
    std::ifstream in(models / "safety.toml");
    std::stringstream text;
    text << in.rdbuf();
    std::string s = text.str();
    const std::string off = "contact_lost_s = 0.0";
    s.replace(s.find(off), off.size(), "contact_lost_s = 0.1");
    std::ofstream(models / "safety.toml") << s;
  }
  expect_handled(run_with("pad-off@2:shoulder_left", "medium", models.string()), 4, "contact_lost",
                 0.25);
}

TEST_F(FaultInjection, ABadFaultIsAUsageErrorThatSaysWhy) {
  struct Case {
    std::string fault, says;
  };
  for (const Case& c : std::vector<Case>{
           {"sensor-stuk@2:alpha1", "did you mean 'sensor-stuck'?"},
           {"sensor-stuck@x:alpha1", "the time must be a number of seconds"},
           {"sensor-stuck@2", "needs a joint"},
           {"sensor-stuck@2:alpha9", "unknown joint 'alpha9'"},
           {"spasm@1:flexon", "did you mean 'flexion'?"},
           {"pad-off@1:7", "unknown pad '7'"},
           {"sensor-dropout@1:alpha1", "takes no target"},
           {"motor-fail", "is not KIND@SECONDS[:TARGET]"},
       }) {
    const ProcessResult r = dorsa(
        {"run", script_, "--sim", "--fault", c.fault, "--sessions", (dir_ / "sessions").string()});
    EXPECT_EQ(r.status, 2) << c.fault << "\n" << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "sessions"));
}

TEST_F(FaultInjection, TheFreeOrthosisNeedsTheEngineersOptionWhichTheManifestRecords) {
  const ProcessResult refused =
      dorsa({"run", script_, "--sim", "--body", "none", "--sessions", (dir_ / "s").string()});
  EXPECT_EQ(refused.status, 7) << refused.err;
  EXPECT_NE(refused.out.find("pad 1 (shoulder_left) reads"), std::string::npos) << refused.out;
  const ProcessResult free = dorsa({"run", script_, "--sim", "--body", "none", "--free-orthosis",
                                    "--sessions", (dir_ / "s").string()});
  EXPECT_EQ(free.status, 0) << free.err;
  std::ifstream manifest(fs::path(last_line(free.out)) / "manifest.json");
  const nlohmann::json m = nlohmann::json::parse(manifest, nullptr, false);
  EXPECT_EQ(m["summary"]["engineer_options"]["free_orthosis"], true) << m.dump(2);
}

}  // namespace
}  // namespace dorsa
