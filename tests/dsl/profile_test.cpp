// Patient profiles: what a valid one gives, and a diagnostic for every kind of mistake.
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dsl/dsl.hpp"

namespace dorsa::dsl {
namespace {

std::vector<std::string> errors(const Result<PatientProfile>& r) {
  std::vector<std::string> out;
  for (const Diagnostic& d : r.diagnostics)
    if (d.severity == Severity::error) out.push_back(d.message);
  return out;
}

Result<PatientProfile> load(std::string_view text) {
  return load_patient_profile(text, "patient.toml");
}

TEST(PatientProfile, ReadsEveryField) {
  const Result<PatientProfile> r = load(R"(id = "p-0042"
name = "A. Patient"
height_m = 1.72
mass_kg = 70
speed_limit_deg_s = 6.5
force_limit_N = 40
notes = "free text"
[maxima]
flexion_deg = 45
extension_deg = 20
side_flexion_left_deg = 15
side_flexion_right_deg = 12.5
rotation_left_deg = 10
rotation_right_deg = 8
)");
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.diagnostics.empty());
  const PatientProfile& p = *r.value;
  EXPECT_EQ(p.id, "p-0042");
  EXPECT_EQ(p.name, "A. Patient");
  EXPECT_EQ(p.profile_path, "patient.toml");
  EXPECT_EQ(p.height_m, 1.72);
  EXPECT_EQ(p.mass_kg, 70.0);
  EXPECT_EQ(p.speed_limit_deg_s, 6.5);
  EXPECT_EQ(p.force_limit_N, 40.0);
  EXPECT_EQ(p.maxima[0].positive_deg, 45.0);
  EXPECT_EQ(p.maxima[0].negative_deg, 20.0);
  EXPECT_EQ(p.maxima[1].positive_deg, 15.0);
  EXPECT_EQ(p.maxima[1].negative_deg, 12.5);
  EXPECT_EQ(p.maxima[2].positive_deg, 10.0);
  EXPECT_EQ(p.maxima[2].negative_deg, 8.0);
}

TEST(PatientProfile, TheYearOfBirthIsAWholePlausibleYear) {
  const Result<PatientProfile> born = load("id = \"p1\"\nborn_year = 1961\n");
  ASSERT_TRUE(born.ok());
  EXPECT_EQ(born.value->born_year, 1961);
  EXPECT_FALSE(load("id = \"p1\"\n").value->born_year.has_value());
  // Whole years only, between 1900 and 2100: a typo guard, named in the error.
  for (const char* bad : {"born_year = 1850", "born_year = 2300", "born_year = 1961.5",
                          "born_year = \"1961\"", "born_year = true"}) {
    const Result<PatientProfile> r = load(std::string("id = \"p1\"\n") + bad + "\n");
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.diagnostics[0].message.find("born_year"), std::string::npos) << bad;
    EXPECT_EQ(r.diagnostics[0].line, 2u) << bad;
  }
}

TEST(PatientProfile, OnlyTheIdIsRequired) {
  const Result<PatientProfile> r = load("id = \"p1\"\n");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value->name, "p1");
  EXPECT_EQ(r.value->maxima[0].positive_deg, kClinicalMaxima[0].positive_deg);
  EXPECT_FALSE(r.value->speed_limit_deg_s);
  EXPECT_FALSE(r.value->force_limit_N);
  EXPECT_FALSE(r.value->height_m);
}

TEST(PatientProfile, TomlSyntaxErrorsHaveTheirPosition) {
  const Result<PatientProfile> r = load("id = \"p1\"\nname = \"unterminated\n");
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].line, 2u);
  EXPECT_NE(r.diagnostics[0].message.find("not valid TOML"), std::string::npos);
}

TEST(PatientProfile, UnknownKeysGetASuggestion) {
  const Result<PatientProfile> r =
      load("id = \"p1\"\nspeed_limit = 5\n[maxima]\nflexion = 40\nelbow_deg = 3\n");
  EXPECT_EQ(errors(r), (std::vector<std::string>{
                           "unknown key `speed_limit`; did you mean `speed_limit_deg_s`?",
                           "unknown key `flexion` in [maxima]; did you mean `flexion_deg`?",
                           "unknown key `elbow_deg` in [maxima]"}));
  EXPECT_EQ(r.diagnostics[0].line, 2u);
  EXPECT_EQ(r.diagnostics[0].column, 1u);
  EXPECT_EQ(r.diagnostics[0].length, 11u);
}

TEST(PatientProfile, WrongTypesAreErrors) {
  const Result<PatientProfile> r =
      load("id = 42\nname = 3\nmass_kg = \"heavy\"\nforce_limit_N = true\nmaxima = 5\n");
  EXPECT_EQ(errors(r),
            (std::vector<std::string>{"`id` must be a string, not an integer",
                                      "`name` must be a string, not an integer",
                                      "`mass_kg` must be a number (kg), not a string",
                                      "`force_limit_N` must be a number (N), not a boolean",
                                      "`maxima` must be a table, not an integer"}));
}

TEST(PatientProfile, ValuesAreBounded) {
  const Result<PatientProfile> r = load(R"(id = "p1"
height_m = 172
mass_kg = 0
speed_limit_deg_s = 0
force_limit_N = 120
[maxima]
flexion_deg = 70
extension_deg = 0
rotation_left_deg = -3
)");
  EXPECT_EQ(errors(r),
            (std::vector<std::string>{
                "`height_m` = 172 m is outside [0.5, 2.5] m: not a plausible height (cm for m?)",
                "`mass_kg` = 0 kg is outside [10, 400] kg: not a plausible mass (g for kg?)",
                "`speed_limit_deg_s` = 0 deg/s is outside (0, 30] deg/s: at most what the "
                "orthosis may move at",
                "`force_limit_N` = 120 N is outside (0, 110] N: at most the lowest ISO/TS 15066 "
                "quasi-static limit of the regions the pads press (abdomen)",
                "`flexion_deg` in [maxima] = 70 deg is outside (0, 60] deg: at most the clinical "
                "maximum of flexion; to keep flexion out of this patient's therapies, do not "
                "write it in their scripts",
                "`extension_deg` in [maxima] = 0 deg is outside (0, 35] deg: at most the clinical "
                "maximum of extension; to keep extension out of this patient's therapies, do not "
                "write it in their scripts",
                "`rotation_left_deg` in [maxima] = -3 deg is outside (0, 18] deg: at most the "
                "clinical maximum of rotation to the left; to keep it out of this patient's "
                "therapies, do not write it in their scripts"}));
}

TEST(PatientProfile, TheIdMustBeSafeAsAFolderName) {
  for (const std::string& id : std::vector<std::string>{"../etc", "a/b", ".hidden", "-x", "p 1", "",
                                                        std::string(65, 'a')}) {
    const Result<PatientProfile> r = load("id = \"" + id + "\"\n");
    EXPECT_FALSE(r.ok()) << id;
  }
  for (const std::string& id : std::vector<std::string>{"p-0001", "P_17.b", std::string(64, 'a')})
    EXPECT_TRUE(load("id = \"" + id + "\"\n").ok()) << id;
  const Result<PatientProfile> missing = load("name = \"x\"\n");
  EXPECT_EQ(errors(missing),
            (std::vector<std::string>{
                "missing `id` (a string: a profile names its patient, e.g. `id = \"p0042\"`)"}));
  EXPECT_EQ(missing.diagnostics[0].line, 0u);
}

TEST(PatientProfile, TheExamplesAreValid) {
  for (const char* name : {"p-0001.toml", "p-0002.toml"}) {
    std::ifstream in(std::string(DORSA_SOURCE_DIR) + "/examples/patients/" + name);
    std::stringstream text;
    text << in.rdbuf();
    const Result<PatientProfile> r = load_patient_profile(text.str(), name);
    EXPECT_TRUE(r.ok()) << name;
    EXPECT_TRUE(r.diagnostics.empty()) << name;
  }
}

TEST(PatientProfile, GarbageIsADiagnostic) {
  for (const std::string& text : std::vector<std::string>{
           std::string("\0\x01\xff[[[", 6), std::string("[a\n[a]\n"), std::string(300, '['),
           std::string("id = \"\xff\"\n"), std::string(2u << 20, 'x')}) {
    const Result<PatientProfile> r = load(text);
    EXPECT_FALSE(r.ok());
    EXPECT_FALSE(r.diagnostics.empty());
  }
}

}  // namespace
}  // namespace dorsa::dsl
