#include "engine/safety/safety_settings.hpp"

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

namespace dorsa::engine {
namespace {

TEST(SafetySettings, TheShippedFileLoads) {
  std::ifstream in(DORSA_SOURCE_DIR "/models/safety.toml");
  std::stringstream text;
  text << in.rdbuf();
  const Result<SafetySettings> r = parse_safety_settings(text.str(), "models/safety.toml");
  ASSERT_TRUE(r.ok()) << (r.diagnostics.empty() ? "" : r.diagnostics[0].message);
  EXPECT_DOUBLE_EQ(r.value->max_tracking_error_deg, 5.0);
  EXPECT_EQ(r.value->max_stale_frames, 5u);
}

TEST(SafetySettings, UnknownKeysWrongTypesAndRangesAreDiagnostics) {
  const Result<SafetySettings> r = parse_safety_settings(
      "[safety]\nmax_tracking_eror_deg = 4\nforce_hold_fraction = \"high\"\n"
      "force_stop_fraction = 9\n",
      "s.toml");
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics.size(), 3u);
  EXPECT_EQ(r.diagnostics[0].line, 2u);
  EXPECT_EQ(r.diagnostics[0].message,
            "unknown key `max_tracking_eror_deg` in [safety]; did you mean "
            "`max_tracking_error_deg`?");
  EXPECT_EQ(r.diagnostics[1].line, 3u);
  EXPECT_NE(r.diagnostics[1].message.find("must be a number"), std::string::npos);
  EXPECT_EQ(r.diagnostics[2].line, 4u);
  EXPECT_NE(r.diagnostics[2].message.find("outside"), std::string::npos);
}

TEST(SafetySettings, TheDriveResponseRuleReadsItsThreeSettingsWithTheirRanges) {
  const Result<SafetySettings> r = parse_safety_settings(
      "[safety]\nunresponsive_effort = 0.4\nunresponsive_error_deg = 0.2\nunresponsive_s = 2\n",
      "s.toml");
  ASSERT_TRUE(r.ok()) << (r.diagnostics.empty() ? "" : r.diagnostics[0].message);
  EXPECT_DOUBLE_EQ(r.value->unresponsive_effort, 0.4);
  EXPECT_DOUBLE_EQ(r.value->unresponsive_error_deg, 0.2);
  EXPECT_DOUBLE_EQ(r.value->unresponsive_s, 2.0);
  const Result<SafetySettings> bad =
      parse_safety_settings("[safety]\nunresponsive_effort = 1.5\nunresponsive_s = 0\n", "s.toml");
  ASSERT_FALSE(bad.ok());
  ASSERT_EQ(bad.diagnostics.size(), 2u);
  EXPECT_EQ(bad.diagnostics[0].line, 2u);
  EXPECT_NE(bad.diagnostics[0].message.find("outside"), std::string::npos)
      << bad.diagnostics[0].message;
  EXPECT_EQ(bad.diagnostics[1].line, 3u);
}

TEST(SafetySettings, StaleFramesAreAnIntegerNeverTruncated) {
  const Result<SafetySettings> fraction =
      parse_safety_settings("[safety]\nmax_stale_frames = 2.5\n", "s.toml");
  ASSERT_FALSE(fraction.ok());
  EXPECT_EQ(fraction.diagnostics.at(0).message,
            "`max_stale_frames` in [safety] must be an integer (ticks), not 2.5");
  const Result<SafetySettings> whole =
      parse_safety_settings("[safety]\nmax_stale_frames = 7\n", "s.toml");
  ASSERT_TRUE(whole.ok());
  EXPECT_EQ(whole.value->max_stale_frames, 7u);
}

TEST(SafetySettings, TomlSyntaxErrorsCarryTheirPosition) {
  const Result<SafetySettings> r = parse_safety_settings("[safety\n", "s.toml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics[0].line, 1u);
}

TEST(SafetySettings, HysteresisMustBeOrdered) {
  const Result<SafetySettings> r = parse_safety_settings(
      "[safety]\nforce_hold_fraction = 0.7\nforce_resume_fraction = 0.9\n", "s.toml");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.diagnostics[0].message.find("hysteresis"), std::string::npos);
}

}  // namespace
}  // namespace dorsa::engine
