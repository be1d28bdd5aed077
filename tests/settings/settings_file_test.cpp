// Each rule of the settings reader (dsl/settings/settings_file.hpp) on a small declaration.
#include "dsl/settings/settings_file.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace dorsa::settings {
namespace {

enum class Scheme { explicit_euler, implicit_euler };
constexpr std::array<Choice<Scheme>, 2> kSchemes{
    {{"explicit", Scheme::explicit_euler}, {"implicit", Scheme::implicit_euler}}};
constexpr std::array<std::string_view, 3> kNames{"alpha1", "alpha2", "theta11"};

struct Example {
  std::string description;
  double period_s = 0.01;
  std::uint32_t frames = 5;
  bool enabled = false;
  Scheme scheme = Scheme::explicit_euler;
  std::vector<std::string> joints;
  std::array<double, 3> com_m{};
  std::array<double, 3> ratios{};
  bool ratios_seen = false;
};

struct Read {
  Example value;
  Diagnostics diagnostics;
  bool ok = false;
};

Read read(std::string_view text) {
  Read r;
  Example& e = r.value;
  SettingsFile file = SettingsFile::parse(text, "x.toml");
  if (file.parsed())
    file.read(
        file.root(), "",
        {string("description", e.description).optional(),
         table("sampling", {real("period_s", e.period_s, Range::closed(1e-4, 1.0), "s"),
                            integer("frames", e.frames, Range::closed(1, 100)).optional(),
                            boolean("enabled", e.enabled).optional(),
                            choice("scheme", e.scheme, kSchemes).optional()}),
         table("body", {strings("joints", e.joints).optional(),
                        reals("com_m", e.com_m, Range::closed(-1.0, 1.0), "m").optional(),
                        per_name("ratios", kNames, "joint", true, e.ratios, Range::more_than(0.0))
                            .optional()
                            .seen(e.ratios_seen)})
             .optional()});
  r.ok = file.ok();
  r.diagnostics = file.take_diagnostics();
  return r;
}

std::string messages(const Read& r) {
  std::string out;
  for (const Diagnostic& d : r.diagnostics)
    out += std::to_string(d.line) + ":" + std::to_string(d.column) + " " + d.message + "\n";
  return out;
}

TEST(SettingsFile, ReadsEveryKindIntoItsTarget) {
  const Read r = read(
      "description = \"d\"\n[sampling]\nperiod_s = 0.005\nframes = 7\nenabled = true\n"
      "scheme = \"implicit\"\n[body]\njoints = [\"alpha1\"]\ncom_m = [0, 0.5, -1]\n"
      "[body.ratios]\nalpha1 = 1\nalpha2 = 2.5\ntheta11 = 3\n");
  ASSERT_TRUE(r.ok) << messages(r);
  EXPECT_EQ(r.value.description, "d");
  EXPECT_DOUBLE_EQ(r.value.period_s, 0.005);
  EXPECT_EQ(r.value.frames, 7u);
  EXPECT_TRUE(r.value.enabled);
  EXPECT_EQ(r.value.scheme, Scheme::implicit_euler);
  EXPECT_EQ(r.value.joints, std::vector<std::string>{"alpha1"});
  EXPECT_EQ(r.value.com_m, (std::array<double, 3>{0.0, 0.5, -1.0}));
  EXPECT_EQ(r.value.ratios, (std::array<double, 3>{1.0, 2.5, 3.0}));
  EXPECT_TRUE(r.value.ratios_seen);
}

TEST(SettingsFile, OptionalKeysKeepTheirDefaults) {
  const Read r = read("[sampling]\nperiod_s = 0.02\n");
  ASSERT_TRUE(r.ok) << messages(r);
  EXPECT_EQ(r.value.frames, 5u);
  EXPECT_FALSE(r.value.ratios_seen);
}

TEST(SettingsFile, UnknownKeysAndTablesGetASuggestion) {
  const Read r = read("[sampling]\nperiod_s = 0.01\nperoid_s = 1\n[sampling.extra]\n[bdy]\n");
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(messages(r),
            "3:1 unknown key `peroid_s` in [sampling]; did you mean `period_s`?\n"
            "4:1 unknown table [sampling.extra]\n"
            "5:1 unknown table [bdy]; did you mean [body]?\n");
}

TEST(SettingsFile, MissingRequiredKeysAndTables) {
  EXPECT_EQ(messages(read("")), "0:0 missing table [sampling]\n");
  EXPECT_EQ(messages(read("[sampling]\n")),
            "1:1 missing `period_s` in [sampling] (a number (s))\n");
}

TEST(SettingsFile, WrongTypesSayWhatIsExpected) {
  EXPECT_EQ(messages(read("[sampling]\nperiod_s = \"fast\"\nenabled = 1\nscheme = 2\n")),
            "2:12 `period_s` in [sampling] must be a number (s), not a string\n"
            "3:11 `enabled` in [sampling] must be true or false, not an integer\n"
            "4:10 `scheme` in [sampling] must be a string, one of `explicit`, `implicit`, not an "
            "integer\n");
}

TEST(SettingsFile, IntegersAreNeverTruncated) {
  EXPECT_EQ(messages(read("[sampling]\nperiod_s = 0.01\nframes = 3.5\n")),
            "3:10 `frames` in [sampling] must be an integer, not 3.5\n");
  const Read whole = read("[sampling]\nperiod_s = 0.01\nframes = 3.0\n");
  EXPECT_TRUE(whole.ok) << messages(whole);
  EXPECT_EQ(whole.value.frames, 3u);
  EXPECT_EQ(messages(read("[sampling]\nperiod_s = 0.01\nframes = 101\n")),
            "3:10 `frames` in [sampling] = 101 is outside [1, 100]\n");
}

TEST(SettingsFile, ValuesOutOfRangeNameTheRangeAndUnit) {
  EXPECT_EQ(messages(read("[sampling]\nperiod_s = 2\n")),
            "2:12 `period_s` in [sampling] = 2 s is outside [0.0001, 1] s\n");
  EXPECT_EQ(messages(read("[sampling]\nperiod_s = nan\n")),
            "2:12 `period_s` in [sampling] must be a finite number, not nan\n");
  EXPECT_EQ(messages(read("[sampling]\nperiod_s = 0.01\n[body]\ncom_m = [0, 2, 0]\n")),
            "4:13 `com_m` in [body] = 2 m is outside [-1, 1] m\n");
}

TEST(SettingsFile, ChoicesListTheWordsAndSuggestOne) {
  EXPECT_EQ(messages(read("[sampling]\nperiod_s = 0.01\nscheme = \"implict\"\n")),
            "3:10 `scheme` in [sampling] cannot be \"implict\": it is one of `explicit`, "
            "`implicit`; did you mean `implicit`?\n");
}

TEST(SettingsFile, PerNameTablesCheckNamesValuesAndCompleteness) {
  EXPECT_EQ(messages(read("[sampling]\nperiod_s = 0.01\n[body.ratios]\nalpha1 = 1\nalpah2 = 2\n"
                          "theta11 = -1\n")),
            "3:1 missing `alpha2` in [body.ratios]: every one needs a value\n"
            "5:1 unknown joint `alpah2` in [body.ratios]; did you mean `alpha2`?\n"
            "6:11 `theta11` in [body.ratios] = -1 is outside > 0\n");
}

TEST(SettingsFile, EveryErrorOfAFileIsReportedTogetherInFileOrder) {
  const Read r = read("zeta = 1\n[sampling]\nperiod_s = 9\nframes = \"x\"\nscheme = \"y\"\n");
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.diagnostics.size(), 4u) << messages(r);
  for (std::size_t i = 1; i < r.diagnostics.size(); ++i)
    EXPECT_LT(r.diagnostics[i - 1].line, r.diagnostics[i].line);
}

TEST(SettingsFile, SyntaxErrorsAndDuplicatesStopAtTheFirst) {
  const Read r = read("[sampling]\nperiod_s = 0.01\nperiod_s = 0.02\n");
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].line, 3u);
  EXPECT_TRUE(r.diagnostics[0].message.starts_with("not valid TOML: ")) << messages(r);
}

TEST(SettingsFile, StringsRefuseControlCharacters) {
  EXPECT_EQ(messages(read("description = \"a\\u0007b\"\n[sampling]\nperiod_s = 0.01\n")),
            "1:15 `description` contains a control character\n");
}

TEST(SettingsFile, ReadingIsBoundedAndAMissingFileIsADiagnostic) {
  const std::filesystem::path dir = std::filesystem::path(DORSA_BINARY_DIR) / "settings_file_test";
  std::filesystem::create_directories(dir);
  {
    std::ofstream big(dir / "big.toml");
    big << "description = \"" << std::string(2000, 'x') << "\"\n";
  }
  SettingsFile big = SettingsFile::read(dir / "big.toml", 1024);
  EXPECT_FALSE(big.ok());
  EXPECT_FALSE(big.parsed());
  const Diagnostics d = big.take_diagnostics();
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].line, 0u);
  EXPECT_NE(d[0].message.find("too large"), std::string::npos) << d[0].message;

  SettingsFile missing = SettingsFile::read(dir / "none.toml");
  const Diagnostics m = missing.take_diagnostics();
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].message, "cannot read the file: No such file or directory");
  SettingsFile folder = SettingsFile::read(dir);
  EXPECT_EQ(folder.take_diagnostics().at(0).message, "cannot read the file: Is a directory");
}

TEST(Range, WordsItsBounds) {
  EXPECT_EQ(Range::closed(0.1, 45).text("deg"), "[0.1, 45] deg");
  EXPECT_EQ(Range::below(0, 1).text(), "[0, 1)");
  EXPECT_EQ(Range::more_than(0).text("Hz"), "> 0 Hz");
  EXPECT_EQ(Range::at_least(1).text(), "\u2265 1");
  EXPECT_FALSE(Range::below(0, 1).contains(1.0));
  EXPECT_TRUE(Range::below(0, 1).contains(0.0));
  EXPECT_FALSE(Range::any().contains(std::numeric_limits<double>::infinity()));
}

}  // namespace
}  // namespace dorsa::settings
