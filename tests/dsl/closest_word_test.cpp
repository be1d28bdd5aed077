// The "did you mean" every reader shares (dsl/text/closest_word.hpp) and the script's UTF-8 form
// of it (dsl/suggest.hpp).
#include "dsl/text/closest_word.hpp"

#include <array>
#include <string_view>

#include <gtest/gtest.h>

#include "dsl/plan/joints.hpp"
#include "dsl/suggest.hpp"

namespace dorsa {
namespace {

constexpr std::array<std::string_view, 4> kKeys{"cutoff_Hz", "factor", "speed_limit_deg_s",
                                                "joint"};

TEST(ClosestWord, CountsATranspositionAsOneEdit) {
  EXPECT_EQ(osa_distance(fold_ascii("jiont"), fold_ascii("joint")), 1u);
  EXPECT_EQ(osa_distance(fold_ascii("flexoin"), fold_ascii("flexion")), 1u);
  EXPECT_EQ(osa_distance(fold_ascii(""), fold_ascii("abc")), 3u);
  EXPECT_EQ(osa_distance(fold_ascii("kitten"), fold_ascii("sitting")), 3u);
}

TEST(ClosestWord, IgnoresCase) {
  EXPECT_EQ(osa_distance(fold_ascii("ALPHA5"), fold_ascii("alpha5")), 0u);
  EXPECT_EQ(closest_name("Factr", kKeys), std::optional<std::string_view>("factor"));
}

TEST(ClosestWord, AllowsMoreEditsForLongerWords) {
  EXPECT_EQ(closest_name("jont", kKeys), std::optional<std::string_view>("joint"));  // 1 of 4
  EXPECT_EQ(closest_name("jxnt", kKeys), std::nullopt);                              // 2 of 4
  EXPECT_EQ(closest_name("cutof_hx", kKeys), std::optional<std::string_view>("cutoff_Hz"));
}

TEST(ClosestWord, TheFirstOfEquallyCloseCandidatesWins) {
  // Every alphaN is one edit from `alpha6`; readers list the likeliest (e.g. the joints a map
  // still misses) first.
  EXPECT_EQ(closest_name("alpha6", kJointNames), std::optional<std::string_view>("alpha1"));
  constexpr std::array<std::string_view, 2> kMissing{"alpha5", "alpha1"};
  EXPECT_EQ(closest_name("alpha6", kMissing), std::optional<std::string_view>("alpha5"));
}

TEST(ClosestWord, CompletesAWordCutShort) {
  EXPECT_EQ(closest_name("speed_limit", kKeys),
            std::optional<std::string_view>("speed_limit_deg_s"));
  EXPECT_EQ(closest_name("spe", kKeys), std::nullopt);  // too short to be a prefix guess
}

TEST(ClosestWord, GivesNothingForEmptyOrOverlongWords) {
  EXPECT_EQ(closest_name("", kKeys), std::nullopt);
  EXPECT_EQ(closest_name(std::string(40, 'j'), kKeys), std::nullopt);
}

TEST(ClosestWord, DidYouMeanQuotesAsAsked) {
  EXPECT_EQ(did_you_mean("factr", kKeys), "; did you mean `factor`?");
  EXPECT_EQ(did_you_mean("factr", kKeys, '\''), "; did you mean 'factor'?");
  EXPECT_EQ(did_you_mean("zzzzzz", kKeys), "");
}

TEST(ClosestWord, ScriptsCompareInCodePoints) {
  // `é` is two bytes but one letter: one substitution away from `e`.
  EXPECT_EQ(dsl::edit_distance("flexión", "flexion"), 1u);
  EXPECT_EQ(dsl::closest_word("extensión", {"extension", "flexion"}),
            std::optional<std::string_view>("extension"));
}

}  // namespace
}  // namespace dorsa
