// `dorsa report`, `dorsa sessions` and `dorsa export` end to end, through the built binary, on
// sessions written by the real recorder: output, JSON keys, exit codes, clear errors.
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include "tests/sessions/synthetic_session.hpp"

namespace dorsa::sessions {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::TempDir;

struct Finished {
  int status = -1;
  std::string out, err;
};

std::string slurp(const fs::path& path) {
  std::ifstream in{path};
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s)
    q += c == '\'' ? std::string{"'\\''"} : std::string(1, c);
  return q + "'";
}

/// Runs dorsa with `args` (and DORSA_HOME=`home` when given) in a shell.
Finished dorsa(const TempDir& tmp, const std::vector<std::string>& args,
               const fs::path& home = {}) {
  std::string command = home.empty() ? "env -u DORSA_HOME " : "env DORSA_HOME=" + quote(home) + " ";
  command += quote(DORSA_BINARY);
  for (const std::string& a : args)
    command += " " + quote(a);
  command +=
      " >" + quote((tmp.path() / "out").string()) + " 2>" + quote((tmp.path() / "err").string());
  Finished run;
  const int raw = std::system(command.c_str());
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  run.out = slurp(tmp.path() / "out");
  run.err = slurp(tmp.path() / "err");
  return run;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = home_.path() / "sessions";
    folder_ = testing::write_session(
        root_, 900, [](Record& r, const StandardColumnIds& ids, std::size_t k) {
          const double t = 0.01 * static_cast<double>(k);
          testing::fill_at_rest(r, ids, t);
          r.set(*ids.meas_deg[column_joint_index(3)], t < 5.0 ? 2.0 : 0.2);  // alpha3
          r.set(*ids.pad_N[4], 31.5);
        });
  }
  std::string relative() const { return fs::relative(folder_, root_).string(); }

  TempDir home_, io_;
  fs::path root_, folder_;
};

TEST_F(Cli, ReportJsonHasTheRequiredKeysAndFigures) {
  const Finished run = dorsa(io_, {"report", folder_.string(), "--json"});
  ASSERT_EQ(run.status, 0) << run.err;
  const json report = json::parse(run.out);
  for (const char* key :
       {"outcome", "duration_s", "samples", "mse_eq31_max_settled", "rms_error_deg",
        "max_abs_error_deg", "convergence_time_s", "joints", "max_pad_force_N"})
    EXPECT_TRUE(report.contains(key)) << key;
  EXPECT_EQ(report["outcome"], "completed");
  EXPECT_EQ(report["samples"], 900);
  EXPECT_NEAR(report["max_abs_error_deg"].get<double>(), 0.2, 1e-6);
  EXPECT_NEAR(report["convergence_time_s"].get<double>(), 5.0, 1e-9);
  EXPECT_EQ(report["joints"][20]["name"], "alpha3");
  EXPECT_NEAR(report["max_pad_force_N"][4].get<double>(), 31.5, 1e-6);

  const Finished all = dorsa(io_, {"report", folder_.string(), "--json", "--settle", "0"});
  ASSERT_EQ(all.status, 0) << all.err;
  EXPECT_NEAR(json::parse(all.out)["max_abs_error_deg"].get<double>(), 2.0, 1e-6);
}

TEST_F(Cli, ReportFindsSessionsUnderTheRootAndPrintsText) {
  Finished run = dorsa(io_, {"report", relative(), "--sessions", root_.string()});
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("Outcome   completed"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("alpha3"), std::string::npos);
  run = dorsa(io_, {"report", relative()}, home_.path());  // via $DORSA_HOME
  EXPECT_EQ(run.status, 0) << run.err;
}

TEST_F(Cli, BadSessionsAndArgumentsExitTwoWithAClearMessage) {
  Finished run = dorsa(io_, {"report", "p0042/no-such-session", "--sessions", root_.string()});
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("no session 'p0042/no-such-session'"), std::string::npos) << run.err;

  run = dorsa(io_, {"report", folder_.string(), "--settle", "-1"});
  EXPECT_EQ(run.status, 2) << run.err;
  run = dorsa(io_, {"report"});
  EXPECT_EQ(run.status, 2) << run.err;

  std::ofstream{folder_ / "manifest.json", std::ios::trunc} << "{\"format\": \"dorsa-se";
  run = dorsa(io_, {"report", folder_.string()});
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("damaged manifest: not valid JSON"), std::string::npos) << run.err;
  EXPECT_EQ(run.err.find("terminate"), std::string::npos) << run.err;
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
}

TEST_F(Cli, ReportMarksAnInterruptedSession) {
  const fs::path dead = testing::record_and_die(root_, 700);
  const Finished run = dorsa(io_, {"report", dead.string(), "--json"});
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.err.find("marked interrupted"), std::string::npos) << run.err;
  const json report = json::parse(run.out);
  EXPECT_EQ(report["outcome"], "interrupted");
  EXPECT_EQ(report["interrupted"]["ticks_recovered"], 700);
  EXPECT_EQ(report["samples"], 700);
}

TEST_F(Cli, SessionsListsEveryFolderAndFlagsDamagedOnes) {
  testing::write_session(root_, 100, [](Record& r, const StandardColumnIds& ids, std::size_t k) {
    testing::fill_at_rest(r, ids, 0.01 * static_cast<double>(k));
  });
  fs::create_directories(root_ / "p0042" / "20200101-000000-broken");
  Finished run = dorsa(io_, {"sessions", "--sessions", root_.string()});
  ASSERT_EQ(run.status, 0) << run.err;
  std::istringstream lines{run.out};
  std::vector<std::string> rows;
  for (std::string line; std::getline(lines, line);)
    rows.push_back(line);
  ASSERT_EQ(rows.size(), 4u) << run.out;                             // header + 3
  EXPECT_NE(rows[1].find("DAMAGED"), std::string::npos) << run.out;  // 2020 sorts first
  EXPECT_NE(rows[2].find("completed"), std::string::npos) << run.out;
  EXPECT_NE(rows[2].find("9.0 s"), std::string::npos) << run.out;
  EXPECT_NE(rows[2].find("0.200 deg"), std::string::npos) << run.out;
  EXPECT_NE(run.err.find("1 of 3"), std::string::npos) << run.err;

  run = dorsa(io_, {"sessions", "--json"}, home_.path());
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(json::parse(run.out).size(), 3u);

  run = dorsa(io_, {"sessions", "--sessions", (home_.path() / "nowhere").string()});
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("no such sessions folder"), std::string::npos) << run.err;
}

TEST_F(Cli, ExportWritesCsvToStdoutOrAPrivateFile) {
  Finished run = dorsa(io_, {"export", folder_.string(), "--csv", "-"});
  ASSERT_EQ(run.status, 0) << run.err;
  std::istringstream lines{run.out};
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("t_s,segment,mode,hold,ref_theta11_deg,ref_vel_theta11_deg_s,", 0), 0u)
      << header;
  std::size_t rows = 0;
  for (std::string line; std::getline(lines, line);)
    ++rows;
  EXPECT_EQ(rows, 900u);

  const fs::path csv = io_.path() / "alpha3.csv";
  run = dorsa(io_, {"export", folder_.string(), "--csv", csv.string(), "--columns",
                    "t_s,meas_alpha3_deg", "--eq31"});
  ASSERT_EQ(run.status, 0) << run.err;
  std::istringstream file{slurp(csv)};
  std::string line;
  std::getline(file, line);
  EXPECT_EQ(line, "t_s,meas_alpha3_deg,mse_eq31");
  std::getline(file, line);
  EXPECT_EQ(line, "0,2,4");
  for (int k = 1; k <= 500; ++k)
    std::getline(file, line);
  EXPECT_EQ(line, "5,0.2,0.040000001192092904");  // float32 0.2, squared in double
  struct stat st {};
  ASSERT_EQ(::stat(csv.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);

  run = dorsa(io_, {"export", folder_.string(), "--csv", "-", "--columns", "t_s,nope"});
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("no telemetry column named nope"), std::string::npos) << run.err;
  run = dorsa(io_, {"export", folder_.string(), "--csv", "-", "--columns", "t_z"});
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("no telemetry column named t_z; did you mean `t_s`?"), std::string::npos)
      << run.err;
  run = dorsa(io_, {"export", folder_.string(), "--csv", "/nonexistent/dir/x.csv"});
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("cannot create"), std::string::npos) << run.err;
}

}  // namespace
}  // namespace dorsa::sessions
