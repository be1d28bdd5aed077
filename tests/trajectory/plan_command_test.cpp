// `dorsa plan` end to end, through the built binary: real scripts, real files, exit statuses.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "dsl/plan/segment_shape.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"
#include "engine/trajectory/reference_csv.hpp"
#include "engine/trajectory/reference_trajectory.hpp"
#include "tests/trajectory/plan_builder.hpp"

namespace dorsa::engine {
namespace {

namespace fs = std::filesystem;

const fs::path kDorsa = fs::path(DORSA_BINARY_DIR) / "app" / "dorsa";
const fs::path kModels = fs::path(DORSA_SOURCE_DIR) / "models";

struct Outcome {
  int status = -1;
  std::string out, err;
};

class PlanCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("dorsa-plan-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::permissions(dir_, fs::perms::owner_all, ignored);
    fs::remove_all(dir_, ignored);
  }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }

  /// Runs dorsa with `args` (already quoted where needed), capturing both streams; standard
  /// output goes to `stdout_path` instead when one is given.
  Outcome dorsa(const std::string& args, const std::string& stdout_path = {}) const {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string target = stdout_path.empty() ? out.string() : stdout_path;
    const std::string command = "DORSA_MODELS='" + kModels.string() + "' '" + kDorsa.string() +
                                "' " + args + " >'" + target + "' 2>'" + err.string() + "'";
    const int raw = std::system(command.c_str());
    Outcome run;
    run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    run.out = stdout_path.empty() ? slurp(out) : std::string{};
    run.err = slurp(err);
    return run;
  }

  static std::string slurp(const fs::path& path) {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

  static std::vector<std::vector<std::string>> rows_of(const std::string& csv) {
    std::vector<std::vector<std::string>> rows;
    std::istringstream lines(csv);
    for (std::string line; std::getline(lines, line);) {
      std::vector<std::string> cells;
      std::istringstream fields(line);
      for (std::string cell; std::getline(fields, cell, ',');)
        cells.push_back(cell);
      rows.push_back(std::move(cells));
    }
    return rows;
  }

  static const LinearKinematicMap& map() {
    static const LinearKinematicMap shipped =
        *load_linear_kinematic_map(kModels / kKinematicMapFileName).value;
    return shipped;
  }

  fs::path dir_;
};

const std::string kFlexion =
    "therapy \"Flexion\"\n"
    "flexion 40 deg in 16 s\n"
    "hold 3 s\n"
    "neutral in 16 s\n";

Plan flexion_plan() {
  return test::PlanBuilder{}
      .move_to(test::flexion(40.0), 16.0)
      .hold(3.0)
      .move_to(kNeutral, 16.0)
      .plan();
}

TEST_F(PlanCommand, WritesOneRowPerSampleMatchingTheLibrary) {
  const fs::path script = write("flexion.dorsa", kFlexion);
  const fs::path csv = dir_ / "flexion.csv";
  const Outcome run = dorsa("plan '" + script.string() + "' --csv '" + csv.string() + "' --linear");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(run.err, "");
  const auto rows = rows_of(slurp(csv));
  ASSERT_EQ(rows.size(), 1u + 35u * 100u + 1u);  // header, duration·rate + 1
  EXPECT_EQ(slurp(csv).substr(0, slurp(csv).find('\n')), reference_csv_header(false));
  ASSERT_EQ(rows[0].size(), 1u + 3u + 23u);
  EXPECT_EQ(rows[0][0], "t");
  EXPECT_EQ(rows[0][1], "flexion");
  EXPECT_EQ(rows[0][4], "theta11");
  EXPECT_EQ(rows[0][26], "alpha5");

  // Every row is the library's reference at i/100 s, to the 6 printed decimals.
  const ReferenceTrajectory reference =
      std::move(*ReferenceTrajectory::build(flexion_plan(), map()).value);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const double t = static_cast<double>(i - 1) / 100.0;
    ASSERT_EQ(std::stod(rows[i][0]), t);
    const ReferenceSample s = reference.at(t);
    for (std::size_t a = 0; a < 3; ++a)
      ASSERT_NEAR(std::stod(rows[i][1 + a]), s.posture[kTrunkAxes[a]], 5e-7) << "t=" << t;
    for (std::size_t j = 0; j < kJointCount; ++j)
      ASSERT_NEAR(std::stod(rows[i][4 + j]), s.position_deg[Eigen::Index(j)], 5e-7)
          << kJointNames[j] << " t=" << t;
  }
  // Known instants: mid-movement, the top, the hold, the end.
  EXPECT_EQ(rows[1 + 800][0], "8");
  EXPECT_EQ(rows[1 + 800][1], "20.000000");
  EXPECT_EQ(rows[1 + 1600][1], "40.000000");
  EXPECT_EQ(rows[1 + 1800][1], "40.000000");
  EXPECT_EQ(rows.back()[0], "35");
  for (std::size_t c = 1; c < rows.back().size(); ++c)
    EXPECT_EQ(rows.back()[c], "0.000000");
  const auto alpha1 = static_cast<Eigen::Index>(column_joint_index(1));
  EXPECT_NEAR(std::stod(rows[1 + 1600][4 + std::size_t(alpha1)]),
              map().coefficients()(alpha1, 0) * 40.0, 5e-7);
}

TEST_F(PlanCommand, RateAndVelocityColumns) {
  const fs::path script = write("flexion.dorsa", kFlexion);
  const fs::path csv = dir_ / "flexion.csv";
  const Outcome run = dorsa("plan '" + script.string() + "' --csv '" + csv.string() +
                            "' --rate 10 --velocity --linear");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto rows = rows_of(slurp(csv));
  ASSERT_EQ(rows.size(), 1u + 35u * 10u + 1u);
  ASSERT_EQ(rows[0].size(), 1u + 2u * (3u + 23u));
  EXPECT_EQ(rows[0][27], "vel_flexion");
  EXPECT_EQ(rows[0][30], "vel_theta11");
  EXPECT_EQ(rows[0][52], "vel_alpha5");
  EXPECT_EQ(rows[1 + 80][0], "8");
  // Peak speed mid-movement, 1 % of it at the ends, 0 in the hold and after the end.
  const double peak = sigmoid_peak_speed(40.0, 16.0);
  EXPECT_NEAR(std::stod(rows[1 + 80][27]), peak, 5e-7);
  EXPECT_NEAR(std::stod(rows[1][27]), 0.01 * peak, 5e-7);
  EXPECT_EQ(rows[1 + 170][27], "0.000000");
  EXPECT_NEAR(std::stod(rows[1 + 270][27]), -peak, 5e-7);
  EXPECT_EQ(rows.back()[27], "0.000000");
  const auto alpha3 = column_joint_index(3);
  EXPECT_NEAR(std::stod(rows[1 + 80][30 + alpha3]),
              map().coefficients()(Eigen::Index(alpha3), 0) * peak, 5e-7);
}

TEST_F(PlanCommand, ARateThatDoesNotDivideTheDurationStillEndsAtTheEnd) {
  const fs::path script = write("short.dorsa", "flexion 10 deg in 3.05 s\nneutral in 3.05 s\n");
  const Outcome run = dorsa("plan '" + script.string() + "' --csv - --rate 2");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto rows = rows_of(run.out);
  ASSERT_EQ(rows.size(), 1u + 13u + 1u);  // 0, 0.5, …, 6 and 6.1
  EXPECT_EQ(rows[13][0], "6");
  EXPECT_EQ(rows[14][0], "6.1");
}

TEST_F(PlanCommand, StandardOutputGetsTheSameCsv) {
  const fs::path script = write("flexion.dorsa", kFlexion);
  const fs::path csv = dir_ / "flexion.csv";
  ASSERT_EQ(dorsa("plan '" + script.string() + "' --csv '" + csv.string() + "'").status, 0);
  const Outcome run = dorsa("plan '" + script.string() + "' --csv -");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(run.out, slurp(csv));
}

TEST_F(PlanCommand, WarmUpCyclesGoToIOverNOfTheAmplitude) {
  const fs::path script =
      write("warmup.dorsa", "warm-up 3 cycles {\n  flexion 45 deg in 16 s\n  neutral in 16 s\n}\n");
  const Outcome run = dorsa("plan '" + script.string() + "' --csv - --rate 1 --linear");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto rows = rows_of(run.out);
  ASSERT_EQ(rows.size(), 1u + 96u + 1u);
  const JointVector full = map().joints_deg(test::flexion(45.0));
  for (int i = 1; i <= 3; ++i) {
    const auto& top = rows[1 + (i - 1) * 32 + 16];
    EXPECT_NEAR(std::stod(top[1]), 45.0 * i / 3.0, 5e-7);
    for (std::size_t j = 0; j < kJointCount; ++j)
      EXPECT_NEAR(std::stod(top[4 + j]), full[Eigen::Index(j)] * i / 3.0, 5e-7) << kJointNames[j];
    EXPECT_EQ(rows[1 + i * 32][1], "0.000000");
  }
}

TEST_F(PlanCommand, AnInvalidScriptPrintsItsDiagnosticsAndExits1) {
  const fs::path script = write("bad.dorsa", "flexion 90 deg in 16 s\nneutral in 16 s\n");
  const fs::path csv = dir_ / "bad.csv";
  const Outcome run = dorsa("plan '" + script.string() + "' --csv '" + csv.string() + "'");
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.err.find(script.string() + ":1:"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("error:"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(csv));
}

TEST_F(PlanCommand, AnInvalidKinematicMapExits1AndAnUnreadableOne2) {
  const fs::path script = write("flexion.dorsa", kFlexion);
  const fs::path bad_map = write("map.toml", "[[joint]]\nname = \"alpha9\"\n");
  Outcome run = dorsa("plan '" + script.string() + "' --csv - --linear --kinematics '" +
                      bad_map.string() + "'");
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.err.find(bad_map.string() + ":2:8: error: unknown joint `alpha9`"),
            std::string::npos)
      << run.err;
  run = dorsa("plan '" + script.string() + "' --csv - --linear --kinematics '" +
              (dir_ / "none").string() + "'");
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("cannot read"), std::string::npos) << run.err;
  // The pad-keeping map is the models folder's: a linear map's file without --linear is a
  // usage error, not silently ignored.
  run = dorsa("plan '" + script.string() + "' --csv - --kinematics '" + bad_map.string() + "'");
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("--linear"), std::string::npos) << run.err;
}

TEST_F(PlanCommand, PatientProfiles) {
  const fs::path script = write("flexion.dorsa", kFlexion);
  const fs::path good =
      write("p.toml", "id = \"p001\"\nname = \"Test Patient\"\n[maxima]\nflexion_deg = 45\n");
  const fs::path strict = write("s.toml", "id = \"p002\"\n[maxima]\nflexion_deg = 30\n");
  const fs::path broken = write("b.toml", "id = \"p003\"\nspeed_limit_deg_s = -3\n");
  const fs::path csv = dir_ / "patient.csv";
  Outcome run = dorsa("plan '" + script.string() + "' --csv '" + csv.string() + "' --patient '" +
                      good.string() + "'");
  ASSERT_EQ(run.status, 0) << run.err;
  struct stat info {};
  ASSERT_EQ(::stat(csv.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0600u);  // derived from a patient's profile: private
  run = dorsa("plan '" + script.string() + "' --csv - --patient '" + strict.string() + "'");
  EXPECT_EQ(run.status, 1);  // 40 deg is beyond this patient's 30
  EXPECT_NE(run.err.find("error:"), std::string::npos);
  run = dorsa("plan '" + script.string() + "' --csv - --patient '" + broken.string() + "'");
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.err.find(broken.string() + ":2:"), std::string::npos) << run.err;
}

TEST_F(PlanCommand, UsageErrorsAndUnreadableOrUnwritableFilesExit2) {
  const fs::path script = write("flexion.dorsa", kFlexion);
  EXPECT_EQ(dorsa("plan '" + script.string() + "'").status, 2);  // no --csv
  EXPECT_EQ(dorsa("plan '" + script.string() + "' --csv - --rate 0").status, 2);
  EXPECT_EQ(dorsa("plan '" + script.string() + "' --csv - --rate fast").status, 2);
  EXPECT_EQ(dorsa("plan '" + script.string() + "' --csv - --rate 5000").status, 2);
  Outcome run = dorsa("plan '" + (dir_ / "missing.dorsa").string() + "' --csv -");
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("cannot read"), std::string::npos) << run.err;
  run = dorsa("plan '" + script.string() + "' --csv '" + (dir_ / "no/such/dir.csv").string() + "'");
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("cannot write"), std::string::npos) << run.err;
  // A folder we may not write into: nothing is left behind, not even the temporary file.
  const fs::path locked = dir_ / "locked";
  fs::create_directory(locked);
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
  if (::geteuid() != 0) {  // root writes anywhere
    run = dorsa("plan '" + script.string() + "' --csv '" + (locked / "x.csv").string() + "'");
    EXPECT_EQ(run.status, 2);
    EXPECT_TRUE(fs::is_empty(locked));
  }
  // Writing to a full device fails at the end, not silently.
  if (fs::exists("/dev/full")) {
    run = dorsa("plan '" + script.string() + "' --csv -", "/dev/full");
    EXPECT_EQ(run.status, 2);
  }
}

TEST_F(PlanCommand, HelpDescribesTheOutput) {
  const Outcome run = dorsa("plan --help");
  EXPECT_EQ(run.status, 0);
  EXPECT_NE(run.out.find("--velocity"), std::string::npos);
  EXPECT_NE(run.out.find("--linear"), std::string::npos);
  EXPECT_NE(run.out.find("Exit status"), std::string::npos);
}

}  // namespace
}  // namespace dorsa::engine
