// The one "did you mean" rule: which names count as plausible typos, and in which order.

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/name_suggestion.hpp"

namespace hilemu::common {
namespace {

TEST(NameSuggestion, EditDistanceCountsTranspositionsAsOneAndIgnoresCase) {
  EXPECT_EQ(edit_distance("WheelSpeed", "WheelSpeed"), 0U);
  EXPECT_EQ(edit_distance("wheelspeed", "WheelSpeed"), 0U);
  EXPECT_EQ(edit_distance("WheelSpede", "WheelSpeed"), 1U);
  EXPECT_EQ(edit_distance("WheelSped", "WheelSpeed"), 1U);
  EXPECT_EQ(edit_distance("", "abc"), 3U);
}

TEST(NameSuggestion, ClosestNamesFirstAndUnrelatedNamesNot) {
  NameSuggester suggester("WheelSpeedFl");
  for (const char* name : {"WheelSpeedFL", "WheelSpeedFR", "YawRate", "WheelSpeedRL"}) suggester.consider(name);
  const auto best = suggester.best(2);
  ASSERT_EQ(best.size(), 2U);
  EXPECT_EQ(best[0], "WheelSpeedFL");
  EXPECT_EQ(best[1], "WheelSpeedFR");
  NameSuggester nothing("Brake");
  nothing.consider("LateralAcceleration");
  EXPECT_TRUE(nothing.best().empty());
}

TEST(NameSuggestion, ANameTheCandidateStartsWithIsSuggestedHoweverShort) {
  EXPECT_EQ(closest_names("--rad", {"--radius", "--speed"}), std::vector<std::string>{"--radius"});
  EXPECT_TRUE(closest_names("ra", {"radius"}).empty()) << "two characters are too few to be a prefix";
}

TEST(NameSuggestion, AtMostCountNamesWithoutRepeats) {
  const std::vector<std::string> candidates{"bus", "bus", "bug", "bun", "bud"};
  EXPECT_EQ(closest_names("bux", candidates), (std::vector<std::string>{"bus", "bug", "bun"}));
  EXPECT_EQ(closest_names("bux", candidates, 1), std::vector<std::string>{"bus"});
}

}  // namespace
}  // namespace hilemu::common
