// The linear kinematic map and its loader (models/kinematic-map.toml).
#include "engine/trajectory/linear_kinematic_map.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

namespace dorsa::engine {
namespace {

const std::filesystem::path kShippedMap =
    std::filesystem::path(DORSA_SOURCE_DIR) / "models" / kKinematicMapFileName;

LinearKinematicMap shipped_map() {
  Result<LinearKinematicMap> result = load_linear_kinematic_map(kShippedMap);
  if (!result.ok()) throw std::runtime_error(result.diagnostics.at(0).message);
  return *result.value;
}

/// path:line:col: severity: message, then each note indented, like the renderer prints them.
std::vector<std::string> lines(const Diagnostics& diagnostics) {
  std::vector<std::string> out;
  const auto one = [](const Diagnostic& d) {
    const char* severity = d.severity == Severity::error     ? "error"
                           : d.severity == Severity::warning ? "warning"
                                                             : "note";
    return d.line == 0
               ? fmt::format("{}: {}: {}", d.path, severity, d.message)
               : fmt::format("{}:{}:{}: {}: {}", d.path, d.line, d.column, severity, d.message);
  };
  for (const Diagnostic& d : diagnostics) {
    out.push_back(one(d));
    for (const Diagnostic& note : d.notes)
      out.push_back("  " + one(note));
  }
  return out;
}

/// A complete, valid map as TOML, one [[joint]] per joint in kJointNames order; `edit` may change
/// the text of joint j's table before it is joined.
std::string map_text(const std::function<std::string(std::size_t, std::string)>& edit = {}) {
  std::string text = "description = \"test map\"\n";
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const double flexion = is_column_joint(j) ? 0.5 : 0.1;
    std::string entry = fmt::format(
        "\n[[joint]]\nname = \"{}\"\ndeg_per_deg = {{ flexion = {}, side_flexion = 0.5, rotation "
        "= 1.0 }}\nmin_deg = -60.0\nmax_deg = 60.0\n",
        kJointNames[j], flexion);
    text += edit ? edit(j, entry) : entry;
  }
  return text;
}

std::vector<std::string> errors_of(const std::string& text) {
  const Result<LinearKinematicMap> result = parse_linear_kinematic_map(text, "map.toml");
  EXPECT_FALSE(result.ok());
  return lines(result.diagnostics);
}

// --- the shipped map ----------------------------------------------------------------------------

TEST(ShippedKinematicMap, LoadsWithoutDiagnostics) {
  const Result<LinearKinematicMap> result = load_linear_kinematic_map(kShippedMap);
  ASSERT_TRUE(result.ok()) << ::testing::PrintToString(lines(result.diagnostics));
  EXPECT_TRUE(result.diagnostics.empty());
  EXPECT_TRUE(result.value->affine());
}

TEST(ShippedKinematicMap, NeutralIsEveryJointAtZero) {
  EXPECT_EQ(shipped_map().joints_deg(kNeutral), JointVector::Zero());
}

TEST(ShippedKinematicMap, ColumnSharesAddUpToTheTrunkAngle) {
  // A trunk angle is the sum of the column's angles on its axis (to first order).
  const LinearKinematicMap map = shipped_map();
  const KinematicCoefficients& c = map.coefficients();
  const auto row = [](std::size_t k) { return static_cast<Eigen::Index>(column_joint_index(k)); };
  EXPECT_DOUBLE_EQ(c(row(1), 0) + c(row(3), 0), 1.0);
  EXPECT_DOUBLE_EQ(c(row(2), 1) + c(row(4), 1), 1.0);
  EXPECT_DOUBLE_EQ(c(row(5), 2), 1.0);
  // Each column joint turns on its own axis only.
  EXPECT_EQ(c(row(1), 1), 0.0);
  EXPECT_EQ(c(row(2), 0), 0.0);
  EXPECT_EQ(c(row(5), 0), 0.0);
}

TEST(ShippedKinematicMap, HipArmsDoNotMoveAndLeftRightArmsMirror) {
  const LinearKinematicMap map = shipped_map();
  const KinematicCoefficients& c = map.coefficients();
  for (std::size_t arm = 5; arm <= 6; ++arm)
    for (std::size_t j = 1; j <= 3; ++j)
      EXPECT_TRUE(c.row(static_cast<Eigen::Index>(arm_joint_index(arm, j))).isZero());
  for (std::size_t arm = 1; arm <= 3; arm += 2)
    for (std::size_t j = 1; j <= 3; ++j) {
      const auto left = static_cast<Eigen::Index>(arm_joint_index(arm, j));
      const auto right = static_cast<Eigen::Index>(arm_joint_index(arm + 1, j));
      EXPECT_EQ(c(left, 0), c(right, 0)) << kJointNames[std::size_t(left)];  // flexion: same
      EXPECT_EQ(c(left, 1), -c(right, 1));  // side flexion: mirrored
    }
}

TEST(ShippedKinematicMap, LimitsHoldEveryClinicalPostureWithATenDegreeMargin) {
  const LinearKinematicMap map = shipped_map();
  const JointLimits needed = map.range_over(kClinicalMaxima);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    EXPECT_LE(map.limits()[j].min_deg, needed[j].min_deg - 10.0) << kJointNames[j];
    EXPECT_GE(map.limits()[j].max_deg, needed[j].max_deg + 10.0) << kJointNames[j];
  }
  // range_over is the true range: every corner of the clinical posture box lies within it, and
  // reaches its bounds.
  JointVector lowest = JointVector::Constant(1e9), highest = JointVector::Constant(-1e9);
  for (double f : {60.0, -35.0})
    for (double s : {20.0, -20.0})
      for (double r : {18.0, -18.0}) {
        const JointVector q = map.joints_deg({f, s, r});
        lowest = lowest.cwiseMin(q);
        highest = highest.cwiseMax(q);
      }
  for (std::size_t j = 0; j < kJointCount; ++j) {
    EXPECT_NEAR(lowest[Eigen::Index(j)], needed[j].min_deg, 1e-12);
    EXPECT_NEAR(highest[Eigen::Index(j)], needed[j].max_deg, 1e-12);
  }
}

RC_GTEST_PROP(ShippedKinematicMapProperty, IsAFunctionOfThePostureAlone, ()) {
  // Same posture, same 23 angles, whatever was asked before and in whatever order.
  static const LinearKinematicMap map = shipped_map();
  const auto postures = *rc::gen::container<std::vector<std::tuple<int, int, int>>>(rc::gen::tuple(
      rc::gen::inRange(-350, 601), rc::gen::inRange(-200, 201), rc::gen::inRange(-180, 181)));
  const auto posture = [](const std::tuple<int, int, int>& t) {
    return TrunkPosture{std::get<0>(t) / 10.0, std::get<1>(t) / 10.0, std::get<2>(t) / 10.0};
  };
  std::vector<JointVector> first;
  for (const auto& p : postures)
    first.push_back(map.joints_deg(posture(p)));
  std::vector<std::size_t> order(postures.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937{*rc::gen::arbitrary<unsigned>()});
  for (std::size_t i : order)
    RC_ASSERT(map.joints_deg(posture(postures[i])) == first[i]);
  // And it is the coefficient matrix times the posture.
  for (std::size_t i = 0; i < postures.size(); ++i) {
    const TrunkPosture p = posture(postures[i]);
    const Eigen::Vector3d x{p.flexion_deg, p.side_flexion_deg, p.rotation_deg};
    RC_ASSERT((map.coefficients() * x - first[i]).cwiseAbs().maxCoeff() <= 1e-12);
  }
}

// --- diagnostics, golden -----------------------------------------------------------------------

TEST(KinematicMapDiagnostics, AValidTextLoads) {
  const Result<LinearKinematicMap> result = parse_linear_kinematic_map(map_text(), "map.toml");
  ASSERT_TRUE(result.ok()) << ::testing::PrintToString(lines(result.diagnostics));
  EXPECT_EQ(result.value->coefficients()(0, 0), 0.1);
  EXPECT_EQ(result.value->limits()[22].max_deg, 60.0);
}

TEST(KinematicMapDiagnostics, InvalidToml) {
  EXPECT_EQ(errors_of("[[joint]]\nname = \"alpha1\nmin_deg = 1\n"),
            std::vector<std::string>{
                "map.toml:2:15: error: not valid TOML: Error while parsing string: unescaped "
                "control characters other than TAB (U+0009) are explicitly prohibited"});
}

TEST(KinematicMapDiagnostics, EmptyFile) {
  EXPECT_EQ(errors_of(""), std::vector<std::string>{
                               "map.toml: error: missing `joint` (one [[joint]] table per joint)"});
}

TEST(KinematicMapDiagnostics, UnknownTopLevelKeyAndJointNotAnArrayOfTables) {
  EXPECT_EQ(errors_of("jiont = 3\njoint = 5\n"),
            (std::vector<std::string>{
                "map.toml:1:1: error: unknown key `jiont`; did you mean `joint`?",
                "map.toml:2:9: error: `joint` must be tables written [[joint]], not an integer"}));
}

TEST(KinematicMapDiagnostics, UnknownJointWithSuggestion) {
  const std::string text = map_text([](std::size_t j, std::string entry) {
    if (kJointNames[j] == "alpha5") entry.replace(entry.find("alpha5"), 6, "alpha6");
    return entry;
  });
  EXPECT_EQ(errors_of(text),
            (std::vector<std::string>{
                "map.toml:136:8: error: unknown joint `alpha6`; did you mean `alpha5`?",
                "  map.toml: note: joints are theta11 ... theta63 (arm i, joint j) and alpha1 ... "
                "alpha5 (the column)",
                "map.toml: error: missing joint `alpha5`: every joint needs exactly one [[joint]] "
                "table"}));
}

TEST(KinematicMapDiagnostics, DuplicateJointPointsAtTheFirst) {
  const std::string text = map_text([](std::size_t j, std::string entry) {
    if (kJointNames[j] == "theta12") entry.replace(entry.find("theta12"), 7, "theta11");
    return entry;
  });
  EXPECT_EQ(errors_of(text),
            (std::vector<std::string>{
                "map.toml:10:8: error: joint `theta11` is defined twice",
                "  map.toml:4:8: note: first defined here",
                "map.toml: error: missing joint `theta12`: every joint needs exactly one [[joint]] "
                "table"}));
}

TEST(KinematicMapDiagnostics, MissingJointsAreListedTogether) {
  const std::string text = map_text([](std::size_t j, std::string entry) {
    return kJointNames[j] == "theta52" || kJointNames[j] == "alpha4" ? std::string{} : entry;
  });
  EXPECT_EQ(errors_of(text),
            std::vector<std::string>{"map.toml: error: missing joints `theta52`, `alpha4`: every "
                                     "joint needs exactly one [[joint]] table"});
}

TEST(KinematicMapDiagnostics, MissingAndMistypedKeys) {
  const std::string text = map_text([](std::size_t j, std::string entry) {
    if (j == 0) return std::string{"\n[[joint]]\nname = \"theta11\"\nmin_deg = \"low\"\n"};
    if (j == 1)
      return std::string{"\n[[joint]]\nname = 12\ndeg_per_deg = 3\nmin_deg = 0\nmax_deg = 1\n"};
    return entry;
  });
  EXPECT_EQ(errors_of(text),
            (std::vector<std::string>{
                "map.toml:3:1: error: missing table `deg_per_deg` of [[joint]] `theta11` (degrees "
                "of joint per degree of each trunk axis)",
                "map.toml:3:1: error: missing `max_deg` in [[joint]] `theta11` (a number (deg))",
                "map.toml:5:11: error: `min_deg` in [[joint]] `theta11` must be a number (deg), "
                "not a string",
                "map.toml:8:8: error: `name` in [[joint]] must be a string, not an integer",
                "map.toml:9:15: error: `deg_per_deg` in [[joint]] must be a table, not an integer",
                "map.toml: error: missing joint `theta12`: every joint needs exactly one [[joint]] "
                "table"}));
}

TEST(KinematicMapDiagnostics, CoefficientsMustNameEachAxisOnceAndBeFinite) {
  const std::string text = map_text([](std::size_t j, std::string entry) {
    if (kJointNames[j] != "alpha1") return entry;
    return std::string{
        "\n[[joint]]\nname = \"alpha1\"\ndeg_per_deg = { flexon = 0.5, side_flexion = inf }\n"
        "min_deg = -60\nmax_deg = 60\nmaxdeg = 3\n"};
  });
  EXPECT_EQ(errors_of(text),
            (std::vector<std::string>{
                "map.toml:113:15: error: missing `flexion`, `rotation` in `deg_per_deg` of "
                "[[joint]] `alpha1`: every one needs a value",
                "map.toml:113:17: error: unknown trunk axis `flexon` in `deg_per_deg` of "
                "[[joint]] `alpha1`; did you mean `flexion`?",
                "map.toml:113:46: error: `side_flexion` in `deg_per_deg` of [[joint]] `alpha1` "
                "must be a finite number, not inf",
                "map.toml:116:1: error: unknown key `maxdeg` in [[joint]] `alpha1`; did you mean "
                "`max_deg`?"}));
}

TEST(KinematicMapDiagnostics, LimitsMustBeOrderedAndContainNeutral) {
  const std::string text = map_text([](std::size_t j, std::string entry) {
    if (kJointNames[j] == "theta11")
      entry.replace(entry.find("min_deg = -60.0"), 15, "min_deg = 70");
    if (kJointNames[j] == "theta12")
      entry.replace(entry.find("min_deg = -60.0"), 15, "min_deg = 5.0");
    return entry;
  });
  EXPECT_EQ(errors_of(text),
            (std::vector<std::string>{
                "map.toml:6:11: error: `min_deg` in [[joint]] `theta11` = 70 deg must be below "
                "`max_deg` = 60 deg",
                "map.toml:12:11: error: the limits [5, 60] deg in [[joint]] `theta12` exclude 0, "
                "the joint's angle in the neutral posture"}));
}

TEST(KinematicMapDiagnostics, LimitsMustHoldTheClinicalMaxima) {
  // alpha5 of this map: 0.5·flexion (60/−35) + 0.5·side flexion (±20) + rotation (±18), so it
  // needs [−45.5, 58] deg.
  const std::string text = map_text([](std::size_t j, std::string entry) {
    if (kJointNames[j] == "alpha5") entry.replace(entry.find("max_deg = 60.0"), 14, "max_deg = 40");
    return entry;
  });
  EXPECT_EQ(errors_of(text),
            std::vector<std::string>{"map.toml:136:8: error: joint `alpha5`: the clinical maxima "
                                     "need [-45.5, 58.0] deg but its limits are [-60, 40] deg"});
}

TEST(KinematicMapDiagnostics, UnreadableFiles) {
  const Result<LinearKinematicMap> missing =
      load_linear_kinematic_map("/nonexistent/kinematic-map.toml");
  EXPECT_EQ(lines(missing.diagnostics),
            std::vector<std::string>{"/nonexistent/kinematic-map.toml: error: cannot read the "
                                     "file: No such file or directory"});
  const Result<LinearKinematicMap> directory = load_linear_kinematic_map(DORSA_SOURCE_DIR);
  EXPECT_EQ(lines(directory.diagnostics),
            std::vector<std::string>{std::string(DORSA_SOURCE_DIR) +
                                     ": error: cannot read the file: Is a directory"});
}

TEST(KinematicMapDiagnostics, GarbageBytesGiveADiagnosticNotACrash) {
  std::string garbage;
  std::mt19937 random{7};
  for (int i = 0; i < 4096; ++i)
    garbage.push_back(static_cast<char>(random() & 0xff));
  const Result<LinearKinematicMap> result = parse_linear_kinematic_map(garbage, "noise.toml");
  EXPECT_FALSE(result.ok());
  ASSERT_FALSE(result.diagnostics.empty());
  EXPECT_EQ(result.diagnostics[0].path, "noise.toml");
}

}  // namespace
}  // namespace dorsa::engine
