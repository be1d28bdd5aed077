// The [force] table through the one settings reader: defaults, ranges, the thresholds' order,
// and the shipped models/force.toml.
#include "engine/force/force_settings.hpp"

#include <string>

#include <gtest/gtest.h>

namespace dorsa::engine {
namespace {

TEST(ForceSettings, AnEmptyTableIsTheDefaults) {
  const Result<ForceSettings> s = parse_force_settings("[force]\n", "force.toml");
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s.value->yield);
  EXPECT_EQ(s.value->yield_fraction, ForceSettings{}.yield_fraction);
  EXPECT_EQ(s.value->abandon_after_s, ForceSettings{}.abandon_after_s);
}

TEST(ForceSettings, ValuesOutOfRangeAndUnknownKeysAreErrorsAtTheirLine) {
  const Result<ForceSettings> s =
      parse_force_settings("[force]\nabandon_after_s = -1.0\n", "force.toml");
  ASSERT_FALSE(s.ok());
  ASSERT_FALSE(s.diagnostics.empty());
  EXPECT_EQ(s.diagnostics.front().line, 2u);
  EXPECT_NE(s.diagnostics.front().message.find("abandon_after_s"), std::string::npos);
  EXPECT_FALSE(parse_force_settings("[force]\nyeild_fraction = 0.8\n", "force.toml").ok());
}

TEST(ForceSettings, TheStallMustLieAboveTheYieldThreshold) {
  const Result<ForceSettings> s =
      parse_force_settings("[force]\nyield_fraction = 0.9\nstall_fraction = 0.9\n", "force.toml");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.diagnostics.front().message.find("stall_fraction"), std::string::npos);
}

TEST(ForceSettings, TheShippedFileLoads) {
  const Result<ForceSettings> s =
      load_force_settings(std::string(DORSA_SOURCE_DIR) + "/models/force.toml");
  ASSERT_TRUE(s.ok());
  EXPECT_LT(s.value->yield_fraction, s.value->stall_fraction);
  EXPECT_LE(s.value->stall_fraction, 1.0);
}

}  // namespace
}  // namespace dorsa::engine
