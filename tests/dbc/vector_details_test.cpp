// What Vector's tools and hand editors write beyond the DBC grammar (issue 13, "The DBC details"):
// `//` comments and the long names of CANdb++ (System...LongSymbol attributes). Each case was found in
// real databases that other parsers load; the test files in tests/dbc/data were written for hilemu.

#include <gtest/gtest.h>

#include <string>

#include "tests/dbc/test_support.hpp"

namespace hilemu::dbc {
namespace {

using test::count;
using test::describe;
using test::has_diagnostic;
using test::load_text;
constexpr Severity warning = Severity::warning;
constexpr Severity error = Severity::error;

std::string data_file(const char* name) { return std::string(HILEMU_SOURCE_DIR) + "/tests/dbc/data/" + name; }

// --- `//` comments ----------------------------------------------------------------------------------

// Before: `error: expected a DBC keyword ..., found '/'` and no database at all, so one note in a file
// made every frame of the bus undecodable.
TEST(LineComment, WholeLineAndTrailingCommentsLoadWithAWarningAtEachComment) {
  const LoadResult result = load_file(data_file("line_comments.dbc"));
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_EQ(count(result, DiagnosticCode::line_comment), 7U) << describe(result);
  EXPECT_EQ(result.warning_count(), 7U) << describe(result);
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::line_comment, 1, 1));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::line_comment, 2, 15));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::line_comment, 5, 12));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::line_comment, 6, 1));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::line_comment, 7, 30));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::line_comment, 8, 58));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::line_comment, 11, 43));
  const Database& database = *result.database;
  EXPECT_EQ(database.version(), "2.0");
  ASSERT_EQ(database.nodes().size(), 1U);
  EXPECT_EQ(database.nodes()[0].name, "PANEL");
  const Message* message = database.find_message("DASH_STATUS");
  ASSERT_NE(message, nullptr);
  EXPECT_EQ(message->senders(), std::vector<std::string>{"PANEL"});
  ASSERT_EQ(message->signals().size(), 2U);
  EXPECT_TRUE(message->signals()[0].receivers().empty());
  EXPECT_EQ(message->signals()[1].value_descriptions().entries().size(), 3U);
}

// A `//` inside a quoted string is text: a comment or unit holding a URL must not lose its tail.
TEST(LineComment, SlashesInsideAStringAreText) {
  const LoadResult result = load_file(data_file("line_comments.dbc"));
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_EQ(result.database->find_message("DASH_STATUS")->signals()[1].comment(),
            "a string keeps its slashes: http://example.org // not a comment");
  const LoadResult unit = load_text("BO_ 1 M: 1 A\n SG_ S : 0|8@1+ (1,0) [0|0] \"km//h\" B\n");
  ASSERT_TRUE(unit.ok()) << describe(unit);
  EXPECT_EQ(count(unit, DiagnosticCode::line_comment), 0U);
  EXPECT_EQ(unit.database->messages()[0].signals()[0].unit(), "km//h");
  EXPECT_EQ(unit.database->messages()[0].signals()[0].receivers(), std::vector<std::string>{"B"});
}

// A single '/' is still not DBC: the error names it where it stands.
TEST(LineComment, ASingleSlashIsStillAnError) {
  const LoadResult result = load_text("BO_ 1 M: 1 A\n/ not a comment\n");
  EXPECT_FALSE(result.ok());
  EXPECT_TRUE(has_diagnostic(result, error, DiagnosticCode::syntax, 2, 1)) << describe(result);
}

// --strict refuses the comments like any other warning.
TEST(LineComment, StrictRefusesComments) {
  LoadOptions options;
  options.warnings_as_errors = true;
  const LoadResult result = load_text("BO_ 1 M: 1 A // sender\n", options);
  EXPECT_FALSE(result.ok());
  EXPECT_TRUE(has_diagnostic(result, error, DiagnosticCode::line_comment, 1, 14)) << describe(result);
}

}  // namespace
}  // namespace hilemu::dbc
