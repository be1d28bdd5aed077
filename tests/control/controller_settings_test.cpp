// The controller settings files: every variant in models/controllers/ loads, and bad files get
// errors that say where (line:column) and why.
#include "engine/control/controller_settings.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

namespace dorsa::engine {
namespace {

const std::filesystem::path kModels = DORSA_SOURCE_DIR "/models";

/// A valid file, to break one line at a time.
const std::string kValid = R"(description = "test"
[feedback]
twisting = "explicit"
error = "measured"
r1_duty = 0.006
r2_duty = 0.003
kp_per_s = 20.0
kd = 0.0
ki_per_s2 = 150.0
integral_limit_duty = 0.5
[model]
model_terms = true
reference_feedforward = true
patient_compensation = true
[differentiator]
kind = "super-twisting"
scheme = "explicit"
known_input = true
L_duty = 0.003
)";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

Result<ControllerSettings> parse(const std::string& text) {
  return parse_controller_settings(text, "test.toml", "test");
}

/// The first error, which must exist.
Diagnostic first_error(const Result<ControllerSettings>& r) {
  EXPECT_FALSE(r.ok());
  for (const Diagnostic& d : r.diagnostics)
    if (d.severity == Severity::error) return d;
  ADD_FAILURE() << "no error";
  return {};
}

TEST(ControllerSettings, EveryVariantLoads) {
  const std::vector<std::string> names = controller_names(kModels);
  EXPECT_EQ(names, (std::vector<std::string>{"linear", "pd", "twisting", "twisting-dob",
                                             "twisting-dob-implicit", "twisting-implicit",
                                             "twisting-kalman", "twisting-paper",
                                             "twisting-paper-implicit"}));
  for (const std::string& name : names) {
    const Result<ControllerSettings> r = load_controller(kModels, name);
    ASSERT_TRUE(r.ok()) << name << ": " << (r.diagnostics.empty() ? "" : r.diagnostics[0].message);
    EXPECT_TRUE(r.diagnostics.empty()) << name << ": " << r.diagnostics[0].message;
    EXPECT_EQ(r.value->name, name);
    EXPECT_FALSE(r.value->description.empty());
    EXPECT_NE(r.value->text.find("[feedback]"), std::string::npos);
  }
}

TEST(ControllerSettings, TheVariantsAreWhatTheirNamesSay) {
  const auto joint = [](const std::string& name) {
    return load_controller(kModels, name).value->joints[column_joint_index(1)];
  };
  const JointControlSettings tw = joint("twisting");
  EXPECT_EQ(tw.law_scheme, Discretization::explicit_euler);
  EXPECT_GT(tw.r1_duty, tw.r2_duty);
  EXPECT_GT(tw.ki_per_s2, 0.0);
  EXPECT_TRUE(tw.model_terms && tw.reference_feedforward && tw.patient_compensation);
  EXPECT_TRUE(tw.differentiator_feed);

  const JointControlSettings im = joint("twisting-implicit");
  EXPECT_EQ(im.law_scheme, Discretization::implicit_euler);
  EXPECT_EQ(im.differentiator_scheme, Discretization::implicit_euler);
  EXPECT_EQ(im.r1_duty, tw.r1_duty);
  EXPECT_EQ(im.ki_per_s2, tw.ki_per_s2);

  const JointControlSettings paper = joint("twisting-paper");  // eq. 30 as printed
  EXPECT_FALSE(paper.model_terms);
  EXPECT_FALSE(paper.reference_feedforward);
  EXPECT_TRUE(paper.patient_compensation);
  EXPECT_EQ(paper.ki_per_s2, 0.0);
  EXPECT_EQ(paper.kp_per_s, 0.0);
  EXPECT_FALSE(paper.differentiator_feed);
  EXPECT_EQ(paper.differentiator_scheme, Discretization::explicit_euler);

  const JointControlSettings pd = joint("pd");
  EXPECT_EQ(pd.rate_estimator, RateEstimator::filtered_difference);
  EXPECT_EQ(pd.r1_duty, 0.0);
  EXPECT_GT(pd.kp_per_s, 0.0);

  const JointControlSettings kalman = joint("twisting-kalman");
  EXPECT_EQ(kalman.rate_estimator, RateEstimator::chain_kalman);
  EXPECT_FALSE(kalman.differentiator_feed);  // kinematic
  EXPECT_EQ(kalman.r1_duty, tw.r1_duty);
  EXPECT_EQ(kalman.ki_per_s2, tw.ki_per_s2);

  for (const char* name : {"twisting-dob", "twisting-dob-implicit"}) {
    const JointControlSettings dob = joint(name);
    EXPECT_EQ(dob.rate_estimator, RateEstimator::chain_kalman) << name;
    EXPECT_TRUE(dob.differentiator_feed && dob.disturbance_observer) << name;
    EXPECT_EQ(dob.ki_per_s2, 0.0) << name;  // the observer, not an integral, learns the load
    EXPECT_EQ(dob.error_signal, ErrorSignal::estimated) << name;
    EXPECT_GT(dob.r1_duty, tw.r1_duty) << name;
  }
  EXPECT_EQ(joint("twisting-dob-implicit").law_scheme, Discretization::implicit_euler);

  const JointControlSettings linear = joint("linear");  // eq. 23 on the STD
  EXPECT_EQ(linear.rate_estimator, RateEstimator::super_twisting);
  EXPECT_EQ(linear.r1_duty, 0.0);
  EXPECT_GT(linear.kd, 0.0);
}

TEST(ControllerSettings, TheChainKalmanFilterAndTheDisturbanceObserver) {
  const std::string kalman = replace(kValid, R"(kind = "super-twisting"
scheme = "explicit"
known_input = true
L_duty = 0.003)",
                                     R"(kind = "chain-kalman"
known_input = true
acceleration_deg_s2 = 3.0
disturbance_step_deg_s2 = 30.0)");
  const Result<ControllerSettings> ok = parse(replace(
      kalman, "error = \"measured\"", "error = \"estimated\"\ndisturbance_observer = true"));
  ASSERT_TRUE(ok.ok()) << first_error(ok).message;
  EXPECT_TRUE(ok.diagnostics.empty());
  EXPECT_EQ(ok.value->joints[0].rate_estimator, RateEstimator::chain_kalman);
  EXPECT_EQ(ok.value->joints[0].kalman.acceleration_deg_s2, 3.0);
  EXPECT_EQ(ok.value->joints[0].kalman.disturbance_step_deg_s2, 30.0);
  EXPECT_TRUE(ok.value->joints[0].disturbance_observer);

  // The observer needs the filter fed the model's prediction.
  const Diagnostic pure = first_error(
      parse(replace(replace(kalman, "known_input = true", "known_input = false"),
                    "error = \"measured\"", "error = \"measured\"\ndisturbance_observer = true")));
  EXPECT_NE(pure.message.find("known_input = true"), std::string::npos) << pure.message;
  EXPECT_EQ(pure.line, 5u);  // disturbance_observer, after error on line 4
  // On the super-twisting differentiator too.
  const Diagnostic std_dob = first_error(parse(replace(
      kValid, "error = \"measured\"", "error = \"measured\"\ndisturbance_observer = true")));
  EXPECT_NE(std_dob.message.find("chain-kalman"), std::string::npos) << std_dob.message;
  // Its tuning is required, positive, and overridable per group.
  const Diagnostic missing = first_error(parse(replace(kalman, "acceleration_deg_s2 = 3.0\n", "")));
  EXPECT_NE(missing.message.find("missing `acceleration_deg_s2`"), std::string::npos)
      << missing.message;
  const Diagnostic zero = first_error(
      parse(replace(kalman, "disturbance_step_deg_s2 = 30.0", "disturbance_step_deg_s2 = 0")));
  EXPECT_NE(zero.message.find("= 0 deg/s² is outside (0, "), std::string::npos) << zero.message;
  const Diagnostic text = first_error(parse(
      replace(kalman, "error = \"measured\"", "error = \"measured\"\ndisturbance_observer = 1")));
  EXPECT_NE(text.message.find("`disturbance_observer` in [feedback] must be true or false"),
            std::string::npos)
      << text.message;
  // The super-twisting differentiator's keys under the chain filter: warnings, not errors.
  const Result<ControllerSettings> stray = parse(kalman + "L_duty = 0.003\n");
  ASSERT_TRUE(stray.ok());
  ASSERT_EQ(stray.diagnostics.size(), 1u);
  EXPECT_EQ(stray.diagnostics[0].severity, Severity::warning);
  EXPECT_NE(stray.diagnostics[0].message.find("`L_duty` is ignored"), std::string::npos)
      << stray.diagnostics[0].message;
  const Result<ControllerSettings> group =
      parse(kalman + "[groups.arms]\ndisturbance_step_deg_s2 = 5.0\n");
  ASSERT_TRUE(group.ok());
  EXPECT_EQ(group.value->joints[column_joint_index(1)].kalman.disturbance_step_deg_s2, 30.0);
  EXPECT_EQ(group.value->joints[0].kalman.disturbance_step_deg_s2, 5.0);  // theta11, an arm
}

TEST(ControllerSettings, ValidTextParsesWithoutDiagnostics) {
  const Result<ControllerSettings> r = parse(kValid);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.diagnostics.empty());
  EXPECT_EQ(r.value->joints[0].kp_per_s, 20.0);
  EXPECT_EQ(r.value->name, "test");
}

TEST(ControllerSettings, InvalidTomlSaysWhere) {
  const Diagnostic d = first_error(parse(replace(kValid, "kd = 0.0", "kd = = 0.0")));
  EXPECT_EQ(d.line, 8u);
  EXPECT_NE(d.message.find("not valid TOML"), std::string::npos);
  EXPECT_EQ(d.path, "test.toml");
}

TEST(ControllerSettings, UnknownKeyWithSuggestion) {
  const Result<ControllerSettings> r =
      parse(replace(kValid, "r1_duty = 0.006", "r1_dutty = 0.006"));
  // In the file's order: the missing r1_duty at the [feedback] header, then the unknown key.
  ASSERT_EQ(r.diagnostics.size(), 2u);
  EXPECT_EQ(r.diagnostics[0].message, "missing `r1_duty` in [feedback] (a number)");
  const Diagnostic& d = r.diagnostics[1];
  EXPECT_EQ(d.line, 5u);
  EXPECT_EQ(d.column, 1u);
  EXPECT_EQ(d.length, 8u);
  EXPECT_NE(d.message.find("unknown key `r1_dutty` in [feedback]"), std::string::npos);
  EXPECT_NE(d.message.find("did you mean `r1_duty`?"), std::string::npos);
}

TEST(ControllerSettings, UnknownTopLevelTable) {
  const Diagnostic d = first_error(parse(kValid + "[differentiater]\n"));
  EXPECT_EQ(d.message, "unknown table [differentiater]; did you mean [differentiator]?");
}

TEST(ControllerSettings, WrongTypes) {
  Diagnostic d = first_error(parse(replace(kValid, "r1_duty = 0.006", "r1_duty = \"0.006\"")));
  EXPECT_EQ(d.line, 5u);
  EXPECT_EQ(d.column, 11u);
  EXPECT_NE(d.message.find("`r1_duty` in [feedback] must be a number, not a string"),
            std::string::npos);
  d = first_error(parse(replace(kValid, "model_terms = true", "model_terms = 1")));
  EXPECT_EQ(d.line, 12u);
  EXPECT_NE(d.message.find("must be true or false, not an integer"), std::string::npos);
  // Integers are numbers.
  EXPECT_TRUE(parse(replace(kValid, "kp_per_s = 20.0", "kp_per_s = 20")).ok());
}

TEST(ControllerSettings, UnknownChoiceWithSuggestion) {
  const Diagnostic d =
      first_error(parse(replace(kValid, "twisting = \"explicit\"", "twisting = \"implict\"")));
  EXPECT_EQ(d.line, 3u);
  EXPECT_NE(d.message.find("`explicit`, `implicit`"), std::string::npos);
  EXPECT_NE(d.message.find("did you mean `implicit`?"), std::string::npos);
}

TEST(ControllerSettings, OutOfRange) {
  const Diagnostic d = first_error(parse(replace(kValid, "kp_per_s = 20.0", "kp_per_s = -1.0")));
  EXPECT_EQ(d.line, 7u);
  EXPECT_NE(d.message.find("outside [0, 10000]"), std::string::npos);
  EXPECT_FALSE(parse(replace(kValid, "L_duty = 0.003", "L_duty = 0")).ok());
  EXPECT_FALSE(parse(replace(kValid, "r1_duty = 0.006", "r1_duty = 1.0")).ok());
}

TEST(ControllerSettings, TwistingNeedsR1AboveR2AboveZero) {
  Diagnostic d = first_error(parse(replace(kValid, "r1_duty = 0.006", "r1_duty = 0.002")));
  EXPECT_EQ(d.line, 5u);
  EXPECT_NE(d.message.find("r1_duty = 0.002 must exceed r2_duty = 0.003"), std::string::npos);
  d = first_error(parse(replace(kValid, "r2_duty = 0.003", "r2_duty = 0.0")));
  EXPECT_EQ(d.line, 6u);
  EXPECT_NE(d.message.find("r2_duty must be > 0"), std::string::npos);
  // No twisting terms at all is a valid choice (pd, linear).
  EXPECT_TRUE(parse(replace(replace(kValid, "r1_duty = 0.006", "r1_duty = 0"), "r2_duty = 0.003",
                            "r2_duty = 0"))
                  .ok());
}

TEST(ControllerSettings, IntegralNeedsRoom) {
  const Diagnostic d =
      first_error(parse(replace(kValid, "integral_limit_duty = 0.5", "integral_limit_duty = 0.0")));
  EXPECT_EQ(d.line, 10u);
  EXPECT_NE(d.message.find("the integral could never act"), std::string::npos);
}

TEST(ControllerSettings, PureDifferentiatorMustBoundTheWholeAcceleration) {
  const Diagnostic d =
      first_error(parse(replace(kValid, "known_input = true", "known_input = false")));
  EXPECT_EQ(d.line, 19u);
  EXPECT_NE(d.message.find("L > r1 + r2 + C"), std::string::npos);
  EXPECT_TRUE(parse(replace(replace(kValid, "known_input = true", "known_input = false"),
                            "L_duty = 0.003", "L_duty = 0.02"))
                  .ok());
}

TEST(ControllerSettings, MissingKeysAndTables) {
  Diagnostic d = first_error(parse(replace(kValid, "kd = 0.0\n", "")));
  EXPECT_EQ(d.line, 2u);  // at the [feedback] header
  EXPECT_NE(d.message.find("missing `kd` in [feedback]"), std::string::npos);
  const std::string no_model = replace(kValid,
                                       "[model]\nmodel_terms = true\nreference_feedforward = "
                                       "true\npatient_compensation = true\n",
                                       "");
  d = first_error(parse(no_model));
  EXPECT_EQ(d.line, 0u);
  EXPECT_NE(d.message.find("missing table [model]"), std::string::npos);
  d = first_error(parse(replace(kValid, "description = \"test\"\n", "")));
  EXPECT_NE(d.message.find("missing `description`"), std::string::npos);
}

TEST(ControllerSettings, ReportsEveryErrorAtOnce) {
  const Result<ControllerSettings> r = parse(
      replace(replace(kValid, "kd = 0.0", "kd = \"x\""), "scheme = \"explicit\"", "scheme = 3"));
  EXPECT_EQ(std::count_if(r.diagnostics.begin(), r.diagnostics.end(),
                          [](const Diagnostic& d) { return d.severity == Severity::error; }),
            2);
}

TEST(ControllerSettings, IrrelevantKeysAreWarnings) {
  const Result<ControllerSettings> r =
      parse(replace(kValid, "L_duty = 0.003", "L_duty = 0.003\ncutoff_Hz = 10.0"));
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].severity, Severity::warning);
  EXPECT_EQ(r.diagnostics[0].line, 20u);
  const std::string difference =
      replace(replace(kValid, "kind = \"super-twisting\"", "kind = \"filtered-difference\""),
              "L_duty = 0.003", "L_duty = 0.003\ncutoff_Hz = 10.0");
  const Result<ControllerSettings> fd = parse(difference);
  ASSERT_TRUE(fd.ok());
  EXPECT_EQ(fd.diagnostics.size(), 3u);  // scheme, known_input, L_duty: ignored
  const Diagnostic d =
      first_error(parse(replace(difference, "error = \"measured\"", "error = \"estimated\"")));
  EXPECT_EQ(d.line, 4u);
  EXPECT_NE(d.message.find("needs an estimator"), std::string::npos);
}

TEST(ControllerSettings, GroupAndJointOverrides) {
  const Result<ControllerSettings> r = parse(kValid +
                                             "[groups.column]\nkp_per_s = 25.0\n"
                                             "[groups.arms]\nki_per_s2 = 100\n"
                                             "[joints.alpha3]\nkp_per_s = 30.0\n");
  ASSERT_TRUE(r.ok()) << r.diagnostics[0].message;
  const auto& j = r.value->joints;
  EXPECT_EQ(j[column_joint_index(1)].kp_per_s, 25.0);
  EXPECT_EQ(j[column_joint_index(3)].kp_per_s, 30.0);  // the joint's own value wins
  EXPECT_EQ(j[column_joint_index(1)].ki_per_s2, 150.0);
  EXPECT_EQ(j[arm_joint_index(2, 3)].kp_per_s, 20.0);
  EXPECT_EQ(j[arm_joint_index(2, 3)].ki_per_s2, 100.0);
}

TEST(ControllerSettings, ThePureDifferentiatorMustBoundTheTwistingsAcceleration) {
  std::string text = kValid;
  text.replace(text.find("known_input = true"), 18, "known_input = false");
  const Diagnostic d = first_error(parse(text));
  // The sum as written, not as binary floating point adds it (0.009000000000000001).
  EXPECT_NE(d.message.find("L_duty = 0.003 must exceed r1_duty + r2_duty = 0.009: the pure"),
            std::string::npos)
      << d.message;
}

TEST(ControllerSettings, OverrideErrorsPointAtTheOverride) {
  Diagnostic d = first_error(parse(kValid + "[groups.arms]\nr2_duty = 0.01\n"));
  EXPECT_EQ(d.line, 21u);
  EXPECT_NE(d.message.find("r1_duty = 0.006 must exceed r2_duty = 0.01"), std::string::npos);
  d = first_error(parse(kValid + "[groups.arm]\nkd = 1.0\n"));
  EXPECT_EQ(d.line, 20u);
  EXPECT_NE(d.message.find("did you mean `arms`?"), std::string::npos);
  d = first_error(parse(kValid + "[joints.theta111]\nkd = 1.0\n"));
  EXPECT_NE(d.message.find("unknown joint `theta111`"), std::string::npos);
  EXPECT_NE(d.message.find("did you mean `theta11`?"), std::string::npos);
  d = first_error(parse(kValid + "[joints.alpha1]\nscheme = \"implicit\"\n"));
  EXPECT_EQ(d.line, 21u);
  EXPECT_NE(d.message.find("override only the gains"), std::string::npos);
  d = first_error(parse(kValid + "[joints.alpha1]\nkp_per_s = \"fast\"\n"));
  EXPECT_NE(d.message.find("`kp_per_s` in [joints.alpha1] must be a number"), std::string::npos);
}

TEST(ControllerSettings, UnknownVariantNameListsTheKnownOnes) {
  const Result<ControllerSettings> r = load_controller(kModels, "twistng");
  const Diagnostic d = first_error(r);
  EXPECT_NE(d.message.find("unknown controller `twistng`"), std::string::npos);
  EXPECT_NE(d.message.find("did you mean `twisting`?"), std::string::npos);
  EXPECT_NE(d.message.find("`pd`"), std::string::npos);
  // Names are looked up among the files, never used as paths.
  EXPECT_FALSE(load_controller(kModels, "../controllers/twisting").ok());
}

TEST(ControllerSettings, MissingFile) {
  const Diagnostic d = first_error(load_controller_settings("/nonexistent/dir/x.toml"));
  EXPECT_EQ(d.line, 0u);
  EXPECT_NE(d.message.find("cannot read"), std::string::npos);
}

TEST(ControllerSettings, FileNameIsTheVariantName) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("dorsa-control-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "controllers");
  std::ofstream(dir / "controllers" / "mine.toml") << kValid;
  const Result<ControllerSettings> r = load_controller(dir, "mine");
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.value->name, "mine");
  EXPECT_EQ(controller_names(dir), std::vector<std::string>{"mine"});
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dorsa::engine
