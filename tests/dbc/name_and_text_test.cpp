// Name suggestions for typos and the display of strings of unknown encoding.

#include <gtest/gtest.h>

#include "dbc/name_suggestion.hpp"
#include "dbc/parser.hpp"
#include "dbc/text_encoding.hpp"

namespace hilemu::dbc {
namespace {

TEST(NameSuggestion, ForMessagesAndSignalsOfADatabase) {
  const LoadResult result = parse("BO_ 1 DRIVER_PEDALS: 8 A\n SG_ GearRequest : 0|4@1+ (1,0) [0|3] \"\" B\n");
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(suggest_message_names(*result.database, "DRIVR_PEDALS"), std::vector<std::string>{"DRIVER_PEDALS"});
  EXPECT_EQ(suggest_signal_names(result.database->messages()[0], "GearReqest"),
            std::vector<std::string>{"GearRequest"});
}

TEST(TextEncoding, Utf8IsValidatedStrictly) {
  EXPECT_TRUE(is_valid_utf8("plain"));
  EXPECT_TRUE(
      is_valid_utf8("\xC2\xB0"
                    "C \xE2\x82\xAC \xF0\x9F\x9A\x97"));
  EXPECT_FALSE(
      is_valid_utf8("\xB0"
                    "C"));                      // Latin-1 degree sign
  EXPECT_FALSE(is_valid_utf8("\xC0\xAF"));      // overlong
  EXPECT_FALSE(is_valid_utf8("\xED\xA0\x80"));  // surrogate
  EXPECT_FALSE(is_valid_utf8("\xE2\x82"));      // truncated
}

TEST(TextEncoding, Windows1252IsConvertedIncludingItsSpecialRange) {
  EXPECT_EQ(to_utf8("\x80 \x96 \xE4"), "\xE2\x82\xAC \xE2\x80\x93 \xC3\xA4");  // euro sign, en dash, a umlaut
  EXPECT_EQ(windows_1252_to_utf8("\x81"), "\xEF\xBF\xBD");                     // unassigned byte
}

}  // namespace
}  // namespace hilemu::dbc
