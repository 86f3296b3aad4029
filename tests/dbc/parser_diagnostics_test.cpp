// Bad input, one class at a time: what is reported, where (line:column), whether it is a warning
// (the rest of the database is usable) or an error (no database), and that the parser goes on to
// report later problems instead of stopping at the first.

#include <gtest/gtest.h>

#include <random>

#include "dbc/parser.hpp"
#include "tests/dbc/test_support.hpp"

namespace hilemu::dbc {
namespace {

using test::count;
using test::describe;
using test::has_diagnostic;
using test::load_text;

constexpr auto error = Severity::error;
constexpr auto warning = Severity::warning;

// --- syntax errors: reported with position and what was expected; no database -------------------

TEST(SyntaxError, MissingColonAfterMessageNameIsReportedAtTheOffendingToken) {
  const LoadResult result = load_text("BU_: A\nBO_ 1 Name 8 A\n");
  EXPECT_FALSE(result.ok());
  ASSERT_TRUE(has_diagnostic(result, error, DiagnosticCode::syntax, 2, 12));
  EXPECT_NE(result.diagnostics[0].message.find("expected ':'"), std::string::npos) << describe(result);
  EXPECT_NE(result.diagnostics[0].message.find("'8'"), std::string::npos) << describe(result);
  EXPECT_EQ(to_string(result.diagnostics[0]).substr(0, 16), "test.dbc:2:12: e");
}

TEST(SyntaxError, UnknownStatementKeyword) {
  const LoadResult result = load_text("BO_ 1 M: 1 A\nFOO_ bar;\n");
  EXPECT_TRUE(has_diagnostic(result, error, DiagnosticCode::syntax, 2, 1));
  EXPECT_NE(result.diagnostics[0].message.find("'FOO_'"), std::string::npos) << describe(result);
}

TEST(SyntaxError, UnterminatedStringPointsAtItsOpeningQuote) {
  const LoadResult result = load_text("BO_ 1 M: 1 A\nCM_ BO_ 1 \"never closed;\nBO_ 2 N: 1 A\n");
  EXPECT_TRUE(has_diagnostic(result, error, DiagnosticCode::syntax, 2, 11));
  EXPECT_NE(result.diagnostics[0].message.find("not terminated"), std::string::npos) << describe(result);
}

TEST(SyntaxError, SignalFieldsEachSayWhatWasExpected) {
  struct Case {
    const char* line;
    std::uint32_t column;
    const char* expected;
  };
  const Case cases[] = {
      {" SG_ S : 0|8@2+ (1,0) [0|1] \"\" B", 14, "byte order"},
      {" SG_ S : 0|8@1* (1,0) [0|1] \"\" B", 15, "'+' (unsigned) or '-'"},
      {" SG_ S : x|8@1+ (1,0) [0|1] \"\" B", 10, "start bit"},
      {" SG_ S : 0|8@1+ 1,0) [0|1] \"\" B", 17, "'('"},
      {" SG_ S : 0|8@1+ (1,0) [0|1] B", 29, "unit string"},
      {" SG_ S X : 0|8@1+ (1,0) [0|1] \"\" B", 8, "multiplexer indicator"},
      {" SG_ S : 0|8@1+ (1,0) [0|1] \"\" B;", 33, "receiver"},
  };
  for (const Case& test_case : cases) {
    const LoadResult result = load_text(std::string("BO_ 1 M: 8 A\n") + test_case.line + "\n");
    EXPECT_FALSE(result.ok()) << test_case.line;
    EXPECT_TRUE(has_diagnostic(result, error, DiagnosticCode::syntax, 2, test_case.column)) << test_case.line;
    ASSERT_FALSE(result.diagnostics.empty());
    EXPECT_NE(result.diagnostics[0].message.find(test_case.expected), std::string::npos) << test_case.line << "\n"
                                                                                         << describe(result);
  }
}

TEST(SyntaxError, IdTooLargeForThirtyTwoBits) {
  const LoadResult result = load_text("BO_ 99999999999 M: 8 A\n");
  EXPECT_TRUE(has_diagnostic(result, error, DiagnosticCode::syntax, 1, 5));
  EXPECT_NE(result.diagnostics[0].message.find("too large"), std::string::npos) << describe(result);
}

TEST(SyntaxError, BinaryGarbageIsNamedByItsByteValue) {
  const LoadResult result = load_text(std::string("BO_ 1 M: 1 A\n\x01\x02\x03\n", 17));
  EXPECT_TRUE(has_diagnostic(result, error, DiagnosticCode::syntax, 2, 1));
  EXPECT_NE(result.diagnostics[0].message.find("byte 0x01"), std::string::npos) << describe(result);
}

TEST(SyntaxError, ReadingResumesAtTheNextStatementSoEveryBadLineIsReported) {
  const LoadResult result = load_text(
      "BO_ 1 M: 8 A\n"
      " SG_ S1 : 0|8@1+ (1,0 [0|1] \"\" B\n"
      " SG_ S2 : 8|8@1+ (1,0) [0|1] \"\" B\n"
      " SG_ S3 : 16|8@9+ (1,0) [0|1] \"\" B\n"
      "BO_ 2 N: 8 A\n");
  EXPECT_FALSE(result.ok());
  EXPECT_EQ(result.error_count(), 2U) << describe(result);
  EXPECT_TRUE(has_diagnostic(result, error, DiagnosticCode::syntax, 2, 23));
  EXPECT_EQ(result.warning_count(), 0U) << "S2 still belongs to M\n" << describe(result);
  EXPECT_TRUE(has_diagnostic(result, error, DiagnosticCode::syntax, 4, 16));
}

TEST(SyntaxError, SignalBeforeAnyMessage) {
  const LoadResult result = load_text(" SG_ S : 0|8@1+ (1,0) [0|1] \"\" B\n");
  EXPECT_TRUE(has_diagnostic(result, error, DiagnosticCode::syntax, 1, 2));
}

TEST(SyntaxError, MissingSemicolonFollowedByGarbageIsAnError) {
  const LoadResult result = load_text("BA_DEF_ \"A\" INT 0 1 junk\n");
  EXPECT_TRUE(has_diagnostic(result, error, DiagnosticCode::syntax, 1, 21));
}

TEST(SyntaxError, ReportingStopsAfterTheErrorLimit) {
  std::string text;
  for (int i = 0; i < 200; ++i) text += "BO_ x\n";
  LoadOptions options;
  options.max_errors = 10;
  const LoadResult result = load_text(text, options);
  EXPECT_EQ(count(result, DiagnosticCode::syntax), 10U);
  EXPECT_EQ(count(result, DiagnosticCode::too_many_errors), 1U);
}

TEST(SyntaxError, UnreadableFileIsReportedWithItsName) {
  const LoadResult result = load_file("/nonexistent/vehicle.dbc");
  EXPECT_FALSE(result.ok());
  ASSERT_EQ(result.diagnostics.size(), 1U);
  EXPECT_EQ(result.diagnostics[0].code, DiagnosticCode::cannot_read_file);
  EXPECT_EQ(to_string(result.diagnostics[0]), "/nonexistent/vehicle.dbc: error: no such file");
}

// --- semantic errors: content that cannot be used --------------------------------------------------

TEST(SemanticError, SignalOfZeroOrMoreThan64Bits) {
  const LoadResult result =
      load_text("BO_ 1 M: 8 A\n SG_ S : 0|0@1+ (1,0) [0|1] \"\" B\n SG_ T : 0|65@1+ (1,0) [0|1] \"\" B\n");
  EXPECT_FALSE(result.ok());
  EXPECT_TRUE(has_diagnostic(result, error, DiagnosticCode::invalid_value, 2, 12));
  EXPECT_TRUE(has_diagnostic(result, error, DiagnosticCode::invalid_value, 3, 12));
}

// --- warnings: questionable content real databases contain; the database is usable ---------------

TEST(Warning, MissingSemicolonBeforeTheNextStatement) {
  const LoadResult result =
      load_text("BO_ 1 M: 1 A\n SG_ S : 0|8@1+ (1,0) [0|1] \"\" B\nCM_ \"net\"\nVAL_ 1 S 0 \"Zero\"\nBO_ 2 N: 1 A\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::missing_semicolon, 3, 10));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::missing_semicolon, 4, 18));
  EXPECT_EQ(result.database->comments()[0], "net");
  EXPECT_EQ(*result.database->messages()[0].signals()[0].value_descriptions().find(0), "Zero");
  EXPECT_EQ(result.database->messages().size(), 2U);
}

TEST(Warning, NumberWithoutLeadingDigit) {
  const LoadResult result = load_text("BO_ 1 M: 2 A\n SG_ S : 0|13@1+ (.25,-500) [-500|.5] \"\" B\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::number_without_leading_digit, 2, 19));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::number_without_leading_digit, 2, 35));
  EXPECT_EQ(result.database->messages()[0].signals()[0].factor(), 0.25);
}

TEST(Warning, NamesStartingWithADigit) {
  const LoadResult result = load_text("BO_ 1275 2017_5: 8 XXX\n SG_ 64_BIT_LE : 0|8@1+ (1,0) [0|1] \"\" XXX\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::name_starts_with_digit, 1, 10));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::name_starts_with_digit, 2, 6));
  EXPECT_NE(result.database->find_message("2017_5"), nullptr);
}

TEST(Warning, CommentForASignalWithoutItsNameGoesToTheMessage) {
  const LoadResult result = load_text("BO_ 304 GAS: 8 A\nCM_ SG_ 304 \"Seems to be platform-agnostic\";\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::comment_without_signal_name, 2, 1));
  EXPECT_EQ(result.database->messages()[0].comment(), "Seems to be platform-agnostic");
}

TEST(Warning, CommentWithoutObjectKeywordGoesToTheMessage) {
  const LoadResult result = load_text("BO_ 145 E: 8 A\nCM_ 145 \"accelerator pedal\";\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::comment_without_object_type, 2, 1));
  EXPECT_EQ(result.database->messages()[0].comment(), "accelerator pedal");
}

TEST(Warning, OverlappingSignalsNameBothAndTheFirstOnesLine) {
  const LoadResult result =
      load_text("BO_ 1 M: 8 A\n SG_ A : 0|8@1+ (1,0) [0|1] \"\" B\n SG_ B : 4|8@1+ (1,0) [0|1] \"\" B\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  ASSERT_TRUE(has_diagnostic(result, warning, DiagnosticCode::overlapping_signals, 3, 2));
  EXPECT_NE(result.diagnostics[0].message.find("'B' overlaps 'A' (line 2)"), std::string::npos) << describe(result);
}

TEST(Warning, SignalNameTwiceInAMessageNamesTheFirstAndLookupsFindIt) {
  const LoadResult result = load_text(
      "BO_ 1 M: 8 A\n SG_ Speed : 0|8@1+ (1,0) [0|0] \"\" B\n SG_ Other : 8|8@1+ (1,0) [0|0] \"\" B\n"
      " SG_ Speed : 16|8@1+ (1,0) [0|0] \"\" B\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  ASSERT_TRUE(has_diagnostic(result, warning, DiagnosticCode::duplicate_name, 4, 2));
  EXPECT_EQ(result.diagnostics[0].message,
            "signal 'Speed' appears twice in message 'M' (first at line 2); lookups by name find the first");
  EXPECT_EQ(result.database->messages()[0].find_signal("Speed")->start_bit(), 0U);
}

TEST(Warning, SignalsOfDifferentMultiplexerValuesMayShareBits) {
  const LoadResult result = load_text(
      "BO_ 1 M: 8 A\n SG_ Mux M : 0|8@1+ (1,0) [0|0] \"\" B\n SG_ A m0 : 8|8@1+ (1,0) [0|0] \"\" B\n"
      " SG_ B m1 : 8|8@1+ (1,0) [0|0] \"\" B\n SG_ C : 12|8@1+ (1,0) [0|0] \"\" B\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_EQ(count(result, DiagnosticCode::overlapping_signals), 1U) << "only C, present with A and B\n"
                                                                    << describe(result);
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::overlapping_signals, 5, 2));
}

TEST(Warning, SignalOutsideThePayloadIsDecodedOnlyFromLongEnoughFrames) {
  const LoadResult result = load_text(
      "BO_ 1 M: 2 A\n SG_ In : 0|8@1+ (1,0) [0|0] \"\" B\n SG_ Out : 16|8@1+ (1,0) [0|0] \"\" B\n"
      " SG_ Never : 511|8@0+ (1,0) [0|0] \"\" B\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::signal_outside_payload, 3, 2));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::signal_outside_payload, 4, 2));
  EXPECT_EQ(result.database->messages()[0].signals()[1].required_length(), 3U);
}

TEST(Warning, DuplicateMessageIdKeepsTheFirstForLookups) {
  const LoadResult result =
      load_text("BO_ 100 First: 8 A\nBO_ 100 Second: 8 A\nBO_ 2147483748 Third: 8 A\nBO_ 2147483748 Fourth: 8 A\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::duplicate_message_id, 2, 1));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::duplicate_message_id, 4, 1));
  EXPECT_EQ(result.database->find_message(100, false)->name(), "First");
  EXPECT_EQ(result.database->find_message(100, true)->name(), "Third");
  EXPECT_EQ(result.database->find_message("Second")->id(), 100U) << "still reachable by name";
}

TEST(Warning, MultiplexedSignalWithoutAUsableMultiplexer) {
  const LoadResult no_switch = load_text("BO_ 1 M: 8 A\n SG_ A m1 : 8|8@1+ (1,0) [0|0] \"\" B\n");
  ASSERT_TRUE(no_switch.ok()) << describe(no_switch);
  EXPECT_TRUE(has_diagnostic(no_switch, warning, DiagnosticCode::undefined_multiplexer, 2, 2));
  EXPECT_FALSE(no_switch.database->messages()[0].signals()[0].is_multiplexed()) << "decoded as a plain signal";

  const LoadResult unreachable =
      load_text("BO_ 1 M: 8 A\n SG_ Mux M : 0|2@1+ (1,0) [0|0] \"\" B\n SG_ A m4 : 8|8@1+ (1,0) [0|0] \"\" B\n");
  ASSERT_TRUE(unreachable.ok());
  EXPECT_TRUE(has_diagnostic(unreachable, warning, DiagnosticCode::undefined_multiplexer, 3, 2))
      << "2 bits cannot hold 4";

  const LoadResult unknown_switch = load_text(
      "BO_ 1 M: 8 A\n SG_ Mux M : 0|2@1+ (1,0) [0|0] \"\" B\n SG_ A m1 : 8|8@1+ (1,0) [0|0] \"\" B\nSG_MUL_VAL_ 1 A "
      "Nope 1-1;\n");
  ASSERT_TRUE(unknown_switch.ok());
  EXPECT_TRUE(has_diagnostic(unknown_switch, warning, DiagnosticCode::undefined_multiplexer, 4, 1));

  const LoadResult no_value = load_text(
      "BO_ 1 M: 8 A\n SG_ Mux m : 0|2@1+ (1,0) [0|0] \"\" B\n SG_ A m1 : 8|8@1+ (1,0) [0|0] \"\" B\nSG_MUL_VAL_ 1 A "
      "Mux 1-1;\n");
  ASSERT_TRUE(no_value.ok()) << describe(no_value);
  EXPECT_TRUE(has_diagnostic(no_value, warning, DiagnosticCode::undefined_multiplexer, 2, 10)) << "'m' without a value";
  EXPECT_EQ(no_value.database->messages()[0].signals()[1].multiplexer_index(), 0U) << "SG_MUL_VAL_ still applies";

  const LoadResult circular = load_text(
      "BO_ 1 M: 8 A\n SG_ X m1M : 0|2@1+ (1,0) [0|0] \"\" B\n SG_ Y m1M : 8|8@1+ (1,0) [0|0] \"\" B\n"
      "SG_MUL_VAL_ 1 X Y 1-1;\nSG_MUL_VAL_ 1 Y X 1-1;\n");
  ASSERT_TRUE(circular.ok()) << describe(circular);
  EXPECT_EQ(count(circular, DiagnosticCode::undefined_multiplexer), 1U) << describe(circular);
}

TEST(Warning, StandardIdAbove11BitsIsTakenAsExtended) {
  const LoadResult result = load_text("BO_ 103596083 BSM_LEFT: 8 A\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::standard_id_above_11_bits, 1, 1));
  const Message& message = result.database->messages()[0];
  EXPECT_TRUE(message.is_extended());
  EXPECT_EQ(result.database->find_message(0x62CC033, true), &message);
}

// Issue 10, point 9: an extended id is printed with its 8 hex digits, never as the standard id it
// would read as.
TEST(Warning, ExtendedIdsArePrintedWithEightHexDigits) {
  const LoadResult result = load_text(
      "BO_ 2147483904 First: 8 A\nBO_ 2147483904 Second: 8 A\nBO_ 256 Third: 8 A\nBO_ 256 Fourth: 8 A\n"
      "BO_ 103596083 BSM_LEFT: 8 A\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  ASSERT_EQ(result.diagnostics.size(), 3U) << describe(result);
  EXPECT_EQ(result.diagnostics[0].message,
            "message 'Second' has the same id 0x00000100 as 'First' (line 1); frames with this id decode as 'First'");
  EXPECT_EQ(result.diagnostics[1].message,
            "message 'Fourth' has the same id 0x100 as 'Third' (line 3); frames with this id decode as 'Third'");
  EXPECT_EQ(result.diagnostics[2].message,
            "message 'BSM_LEFT' has standard id 0x62CC033 above 0x7FF without the extended flag (bit 31); taken as "
            "29-bit id 0x062CC033");
}

// Issue 10, point 9: a file without messages loads, but not silently.
TEST(Warning, FileWithoutMessagesSaysTheDatabaseIsEmpty) {
  for (const char* text : {"", "\n  \r\n\t\n", "\xEF\xBB\xBF", "VERSION \"\"\nNS_ :\nBS_:\nBU_: A B\n"}) {
    const LoadResult result = load_text(text);
    ASSERT_TRUE(result.ok()) << describe(result);
    ASSERT_EQ(result.diagnostics.size(), 1U) << describe(result);
    EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::empty_database, 1, 1));
    EXPECT_EQ(to_string(result.diagnostics[0]),
              "test.dbc:1:1: warning: the file defines no message (BO_); the database is empty");
  }
  LoadOptions strict;
  strict.warnings_as_errors = true;
  EXPECT_FALSE(load_text("", strict).ok());
  EXPECT_EQ(count(load_text("BO_ 1 M: 8 A\n"), DiagnosticCode::empty_database), 0U);
}

TEST(Warning, IdBeyond29BitsCannotBeMatchedOrEncoded) {
  const LoadResult result = load_text("BO_ 1075054137 BDB1F01_14: 8 CGW\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" B\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::id_above_29_bits, 1, 1));
  EXPECT_FALSE(result.database->messages()[0].has_frame_id());
  EXPECT_EQ(result.database->find_message(1075054137U & 0x1FFFFFFFU, true), nullptr);
}

TEST(Warning, VectorIndependentSignalsPseudoMessageIsQuiet) {
  const LoadResult result = load_text(
      "BO_ 3221225472 VECTOR__INDEPENDENT_SIG_MSG: 0 Vector__XXX\n SG_ A : 0|8@1+ (1,0) [0|0] \"\" B\n"
      " SG_ B : 0|8@1+ (1,0) [0|0] \"\" B\n");
  ASSERT_TRUE(result.ok());
  EXPECT_TRUE(result.diagnostics.empty()) << describe(result);
  EXPECT_FALSE(result.database->messages()[0].has_frame_id());
}

TEST(Warning, ReferencesToObjectsThatDoNotExist) {
  const LoadResult result = load_text(
      "BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" B\n"
      "CM_ BO_ 999 \"x\";\nCM_ SG_ 1 Nope \"y\";\nVAL_ 1 Other 0 \"a\" ;\nBA_DEF_ BU_ \"N\" INT 0 1;\nBA_ \"N\" BU_ "
      "Ghost 1;\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::unknown_reference, 3, 1));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::unknown_reference, 4, 1));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::unknown_reference, 5, 1));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::unknown_reference, 7, 1));
}

TEST(Warning, AttributeValuesThatDoNotFitTheirDefinition) {
  const LoadResult result = load_text(
      "BO_ 1 M: 8 A\nBA_DEF_ BO_ \"Kind\" ENUM \"a\",\"b\";\nBA_DEF_ BO_ \"Count\" INT 0 10;\n"
      "BA_ \"Kind\" BO_ 1 5;\nBA_ \"Count\" BO_ 1 \"many\";\nBA_ \"Undefined\" BO_ 1 3;\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::attribute_mismatch, 4, 18));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::attribute_mismatch, 5, 19));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::attribute_mismatch, 6, 23));
  EXPECT_EQ(result.database->attribute(result.database->messages()[0], "Undefined")->integer, 3) << "kept as written";
}

TEST(Warning, QuestionableSignalsAndMessages) {
  const LoadResult result = load_text(
      "BO_ 1 M: 8 A\n SG_ Zero : 0|8@1+ (0,5) [0|0] \"\" B\n SG_ Inverted : 8|8@1+ (1,0) [10|0] \"\" B\n"
      " SG_ F : 16|16@1- (1,0) [0|0] \"\" B\nSIG_VALTYPE_ 1 F : 1;\nBO_ 2 Big: 100 A\nBO_ 3 Odd: 13 A\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::questionable_signal, 2, 2));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::questionable_signal, 3, 2));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::questionable_signal, 5, 1)) << "float needs 32 bits";
  EXPECT_EQ(result.database->messages()[0].signals()[2].value_type(), ValueType::integer);
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::questionable_message, 6, 1));
  EXPECT_TRUE(has_diagnostic(result, warning, DiagnosticCode::questionable_message, 7, 1));
}

TEST(Warning, StrictModeTurnsWarningsIntoErrors) {
  LoadOptions options;
  options.warnings_as_errors = true;
  const LoadResult result = load_text("BO_ 1 M: 8 A\nBO_ 1 N: 8 A\n", options);
  EXPECT_FALSE(result.ok());
  EXPECT_TRUE(has_diagnostic(result, error, DiagnosticCode::duplicate_message_id, 2, 1));
}

TEST(Robustness, RandomMixturesOfDbcTokensNeverCrashOrHang) {
  // The fuzzers do this at scale; this keeps a quick deterministic sample in every test run
  // (and under ASan/UBSan in the asan preset).
  const char* pieces[] = {"BO_ ",
                          "SG_ ",
                          "CM_ ",
                          "BA_DEF_ ",
                          "BA_ ",
                          "VAL_ ",
                          "SG_MUL_VAL_ ",
                          "EV_ ",
                          "\"",
                          "\\\"",
                          ":",
                          "|",
                          "@",
                          "0",
                          "1",
                          "+",
                          "-",
                          "(",
                          ")",
                          "[",
                          "]",
                          ",",
                          ";",
                          "\n",
                          " ",
                          "M",
                          "m1",
                          "m2M",
                          "4294967295",
                          "99999999999999999999",
                          "1e999",
                          ".5",
                          "x",
                          "\xFF",
                          "\t",
                          "BU_:"};
  std::mt19937 random(3);
  for (int run = 0; run < 3000; ++run) {
    std::string text;
    const int length = static_cast<int>(random() % 60);
    for (int i = 0; i < length; ++i) text += pieces[random() % std::size(pieces)];
    const LoadResult result = load_text(text);
    if (result.ok()) {
      // Whatever loaded must decode any frame without trouble.
      std::vector<double> values(result.database->max_signal_count());
      std::vector<SignalState> states(result.database->max_signal_count());
      for (const Message& message : result.database->messages()) {
        Frame frame = message.empty_frame(0xA5);
        frame.length = 64;
        message.decode(frame, values, states);
      }
    }
  }
  SUCCEED();
}

}  // namespace
}  // namespace hilemu::dbc
