// `dorsa run --sim` and `dorsa demo` end to end: the real binary, real sessions on disk, real
// signals. The simulated orthosis runs ~40× real time, so the scripts here are short; the signal
// tests pace the loop by the clock (--realtime) so that "when" means something.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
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
      {"run", path, "--sim", "--body", "medium", "--sessions", sessions_.string(), "--seed", "7"});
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
  // Each field where a reader looks for it, with what this run was.
  std::ifstream script_file(path);
  const std::string script_text{std::istreambuf_iterator<char>(script_file), {}};
  EXPECT_EQ(manifest.value("outcome", ""), "completed") << manifest.dump(2);
  EXPECT_EQ(manifest.value("therapy", ""), "test");
  EXPECT_EQ(manifest["script"].value("path", ""), path);
  EXPECT_EQ(manifest["script"].value("text", ""), script_text);
  EXPECT_EQ(manifest["patient"].value("id", ""), "anonymous");
  EXPECT_EQ(manifest["plant"].value("kind", ""), "sim");
  EXPECT_EQ(manifest["plant"].value("model", ""), "medium");
  EXPECT_EQ(manifest["controller"].value("name", ""), "twisting");
  EXPECT_TRUE(manifest["controller"]["settings"].is_object());
  EXPECT_FALSE(manifest["controller"]["settings"].empty());
  EXPECT_EQ(manifest.value("seed", 0u), 7u);
  EXPECT_EQ(manifest.value("control_period_s", 0.0), 0.01);
  EXPECT_TRUE(manifest["end_utc"].is_string());
  // 8 s of therapy and the 0.5 s tail at T = 10 ms, every record written.
  EXPECT_NEAR(manifest["counts"].value("ticks", 0.0), 851.0, 3.0);
  EXPECT_EQ(manifest["counts"].value("written_records", 0u), manifest["counts"].value("ticks", 1u));
  EXPECT_EQ(manifest["counts"].value("dropped_records", 1u), 0u);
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

// Eq. 5 through the real `dorsa run` and `dorsa report`: a flexion-only therapy identifies the
// flexion stiffness and says why the other two axes have none (docs/force.md, docs/reports.md).
TEST_F(RunCommand, TheReportCarriesTheIdentifiedStiffnessOrWhyThereIsNone) {
  const fs::path path = dir_ / "flexion.dorsa";
  std::ofstream(path) << "therapy \"flexion\"\nflexion 25 deg in 9 s\nneutral in 9 s\nhold 1 s\n";
  const ProcessResult r = run({"run", path.string(), "--sim", "--body", "firm", "--sessions",
                               sessions_.string(), "--seed", "3"});
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path folder = last_line(r.out);
  EXPECT_TRUE(has_event(events(folder), "stiffness_identified"));

  const ProcessResult json = run({"report", folder.string(), "--json"});
  ASSERT_EQ(json.status, 0) << json.err;
  const nlohmann::json report = nlohmann::json::parse(json.out, nullptr, false);
  ASSERT_TRUE(report.is_object()) << json.out;
  const nlohmann::json& k = report["identified_stiffness"];
  ASSERT_TRUE(k.is_object()) << report["clinical"].dump(2);
  ASSERT_TRUE(k["flexion"].is_number()) << k.dump(2);
  // The firm dummy: 0.50 N·m/deg along the map's flexion (tests/identification computes it from
  // the body's file); here only that the figure is the firm's order, not a soft body's.
  EXPECT_GT(k["flexion"].get<double>(), 0.3);
  EXPECT_LT(k["flexion"].get<double>(), 0.7);
  for (const char* axis : {"side_flexion", "rotation"}) {
    EXPECT_TRUE(k[axis].is_null()) << axis;
    const std::string reason = k["reasons"].value(axis, "");
    EXPECT_EQ(reason.rfind("not excited: ", 0), 0u) << reason;
  }

  const ProcessResult text = run({"report", folder.string()});
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_NE(text.out.find("identified stiffness (eq. 5): flexion 0."), std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("rotation none (not excited: rotation spanned"), std::string::npos)
      << text.out;
}

/// A movement the firm dummy resists beyond its limit, repeated twice, with a yield allowed only
/// 2° of give (the models folder's force.toml, as a site would set it): each repetition is
/// abandoned, the event names its segment, line and repetition, and the report counts the
/// abandons against that movement and not its repetitions as done.
TEST_F(RunCommand, AbandonedRepetitionsAreCountedPerMovementInTheReport) {
  const fs::path models = dir_ / "models";
  fs::copy(fs::path(DORSA_SOURCE_DIR) / "models", models, fs::copy_options::recursive);
  {
    // The site's settings: the yield may give 2° at most and a hold at the limit abandons after
    // 2 s (the shipped file's own lines for these keys replaced).
    std::ifstream in(models / "force.toml");
    std::ostringstream kept;
    for (std::string line; std::getline(in, line);)
      if (line.rfind("max_yield_deg", 0) != 0 && line.rfind("abandon_after_s", 0) != 0)
        kept << line << '\n';
    in.close();
    std::ofstream(models / "force.toml")
        << kept.str() << "max_yield_deg = 2.0\nabandon_after_s = 2.0\n";
  }
  const std::string path = script("abandon.dorsa",
                                  "therapy \"too far twice\"\n"
                                  "force limit 20 N\n"
                                  "repeat 2 {\n"
                                  "  flexion 35 deg in 12 s\n"
                                  "  hold 2 s\n"
                                  "  neutral in 12 s\n"
                                  "}\n"
                                  "side flexion left 5 deg in 5 s\n"
                                  "neutral in 5 s\n");
  const ProcessResult r = run({"--models", models.string(), "run", path, "--sim", "--body", "firm",
                               "--sessions", sessions_.string()});
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const fs::path folder = last_line(r.out);
  std::vector<nlohmann::json> abandons;
  for (const nlohmann::json& e : events(folder))
    if (e.is_object() && e.value("kind", "") == "movement_abandoned") abandons.push_back(e);
  ASSERT_EQ(abandons.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const nlohmann::json& d = abandons[i]["details"];
    EXPECT_EQ(d.value("line", 0), 4) << d.dump();
    EXPECT_EQ(d.value("repetition", 0), static_cast<int>(i + 1)) << d.dump();
    EXPECT_EQ(d.value("repetitions", 0), 2) << d.dump();
    EXPECT_EQ(d.value("segment", -1), static_cast<int>(3 * i)) << d.dump();  // 0-based
    EXPECT_NE(abandons[i]
                  .value("message", "")
                  .find("(line 4, repetition " + std::to_string(i + 1) + " of 2) not completed"),
              std::string::npos)
        << abandons[i].dump();
  }

  const ProcessResult json =
      run({"--models", models.string(), "report", folder.string(), "--json"});
  ASSERT_EQ(json.status, 0) << json.err;
  const nlohmann::json report = nlohmann::json::parse(json.out, nullptr, false);
  ASSERT_TRUE(report.is_object()) << json.out;
  const nlohmann::json& clinical = report["clinical"];
  EXPECT_EQ(clinical.value("abandoned_movements", 0), 2) << clinical.dump(2);
  bool flexion = false, side = false;
  for (const nlohmann::json& m : clinical["movements"]) {
    if (m.value("line", 0) == 4) {
      flexion = true;
      EXPECT_EQ(m.value("planned_repetitions", 0), 2) << m.dump();
      EXPECT_EQ(m.value("abandoned", 0), 2) << m.dump();
      EXPECT_EQ(m.value("done_repetitions", -1), 0) << m.dump();
    } else if (m.value("line", 0) == 8) {
      side = true;
      EXPECT_EQ(m.value("abandoned", -1), 0) << m.dump();
      EXPECT_EQ(m.value("done_repetitions", 0), 1) << m.dump();
    }
  }
  EXPECT_TRUE(flexion && side) << clinical["movements"].dump(2);
  const ProcessResult text = run({"--models", models.string(), "report", folder.string()});
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_NE(text.out.find("(2 abandoned)"), std::string::npos) << text.out;
}

TEST_F(RunCommand, APatientsSessionsAreFiledUnderTheirId) {
  const std::string profile = script("p.toml",
                                     "id = \"p0042\"\nname = \"Test Patient\"\n\n[maxima]\n"
                                     "flexion_deg = 30\n");
  const ProcessResult r = run({"run", therapy(8.0), "--sim", "--body", "none", "--free-orthosis",
                               "--patient", profile, "--sessions", sessions_.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path folder = last_line(r.out);
  EXPECT_EQ(folder.parent_path().filename(), "p0042");
  const nlohmann::json manifest = read_json(folder / "manifest.json");
  EXPECT_EQ(manifest["patient"], (nlohmann::json{{"id", "p0042"}}))
      << "the manifest names the patient by id only";
  EXPECT_EQ(manifest["plant"].value("model", ""), "none");
  // Nowhere else either: not in any field of any depth.
  EXPECT_EQ(manifest.dump().find("Test Patient"), std::string::npos);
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
      {{"run", good, "--sim", "--body", "mediun"},
       2,
       "unknown body 'mediun'; did you mean 'medium'? (the bodies are: "},
      // The option's old name names the new one rather than running anything.
      {{"run", good, "--sim", "--dummy", "soft"}, 2, "--dummy is now --body"},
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
  Process p(dorsa({"run", therapy(24.0), "--sim", "--body", "soft", "--realtime", "--sessions",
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
  Process p(dorsa({"run", therapy(24.0), "--sim", "--body", "soft", "--realtime", "--sessions",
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
    Process p(dorsa({"run", therapy(40.0), "--sim", "--body", "medium", "--realtime", "--sessions",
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

/// A CSV of numbers with a header, as columns by name.
std::map<std::string, std::vector<double>> csv_columns(const std::string& text) {
  std::istringstream lines(text);
  std::string line;
  std::vector<std::string> names;
  std::map<std::string, std::vector<double>> columns;
  if (!std::getline(lines, line)) return columns;
  std::istringstream header(line);
  for (std::string cell; std::getline(header, cell, ',');)
    names.push_back(cell);
  while (std::getline(lines, line)) {
    std::istringstream row(line);
    std::size_t c = 0;
    for (std::string cell; std::getline(row, cell, ',') && c < names.size(); ++c)
      columns[names[c]].push_back(std::stod(cell));
  }
  return columns;
}

TEST_F(RunCommand, PlanWritesTheReferencesRunTracks) {
  // Movements that bend the column and swing the arms, so that the pad-keeping map and the
  // linear one part (the arms' joints are where they differ).
  const std::string path = script("mixed.dorsa",
                                  "therapy \"mixed\"\nflexion 10 deg in 4 s\n"
                                  "rotation left 6 deg in 3 s\nhold 1 s\nneutral in 4 s\n");
  const ProcessResult planned = run({"plan", path, "--csv", "-", "--velocity"});
  ASSERT_EQ(planned.status, 0) << planned.err;
  const ProcessResult linear = run({"plan", path, "--csv", "-", "--linear"});
  ASSERT_EQ(linear.status, 0) << linear.err;
  const ProcessResult ran = run({"run", path, "--sim", "--sessions", sessions_.string()});
  ASSERT_EQ(ran.status, 0) << ran.err;
  std::vector<std::string> export_args{"export", last_line(ran.out), "--csv", "-", "--columns"};
  std::string columns = "t_s";
  for (const char* name :
       {"theta11", "theta12", "theta13", "theta21", "theta22", "theta23", "theta31", "theta32",
        "theta33", "theta41", "theta42", "theta43", "theta51", "theta52", "theta53", "theta61",
        "theta62", "theta63", "alpha1",  "alpha2",  "alpha3",  "alpha4",  "alpha5"})
    columns += std::string(",ref_") + name + "_deg,ref_vel_" + name + "_deg_s";
  export_args.push_back(columns);
  const ProcessResult exported = run(export_args);
  ASSERT_EQ(exported.status, 0) << exported.err;

  const auto plan = csv_columns(planned.out), lin = csv_columns(linear.out),
             rec = csv_columns(exported.out);
  ASSERT_EQ(plan.at("t").size(), 1201u);  // 12 s at 100 Hz, both ends
  // The run's record at each planned instant: same references, to the float32 the telemetry
  // keeps (6e-8 relative) and the 6 decimals plan prints (5e-7).
  std::size_t matched = 0;
  double worst_linear_gap = 0.0;
  const std::vector<double>& t_s = rec.at("t_s");
  for (std::size_t r = 0; r < t_s.size(); ++r) {
    const double i = std::round(t_s[r] * 100.0);
    if (std::abs(t_s[r] * 100.0 - i) > 1e-6 || i < 0 || i >= 1201) continue;
    const auto k = static_cast<std::size_t>(i);
    ASSERT_NEAR(plan.at("t")[k], t_s[r], 1e-9);
    ++matched;
    for (const auto& [name, values] : rec) {
      if (name == "t_s") continue;
      const bool velocity = name.starts_with("ref_vel_");
      const std::string joint =
          velocity ? name.substr(8, name.size() - 8 - 6) : name.substr(4, name.size() - 4 - 4);
      const double expected = plan.at(velocity ? "vel_" + joint : joint)[k];
      ASSERT_NEAR(values[r], expected, 6e-7 + 1.2e-7 * std::abs(expected))
          << name << " at t = " << t_s[r];
      if (!velocity)
        worst_linear_gap = std::max(worst_linear_gap, std::abs(lin.at(joint)[k] - values[r]));
    }
  }
  EXPECT_EQ(matched, 1201u) << "every planned instant is a recorded tick";
  // And the comparison can fail: the linear map's references are not what the orthosis follows.
  EXPECT_GT(worst_linear_gap, 0.05);
}

}  // namespace
}  // namespace dorsa
