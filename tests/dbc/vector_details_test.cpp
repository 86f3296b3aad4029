// What Vector's tools and hand editors write beyond the DBC grammar (issue 13, "The DBC details"):
// `//` comments and the long names of CANdb++ (System...LongSymbol attributes). Each case was found in
// real databases that other parsers load; the test files in tests/dbc/data were written for hilemu.

#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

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

// --- long names (System...LongSymbol) -------------------------------------------------------------

// Before: the truncated names everywhere (decode printed 'DoorStatusFrontLeftDoorModule_0', a lookup
// of the real name found nothing, so a mapping or `dbc encode` by the name in the spec failed).
TEST(LongName, TheLongNameIsTheNameOfMessagesSignalsNodesAndEnvironmentVariables) {
  const LoadResult result = load_file(data_file("long_names.dbc"));
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_EQ(result.warning_count(), 0U) << describe(result);
  const Database& database = *result.database;
  const Message* door = database.find_message(0x400, false);
  ASSERT_NE(door, nullptr);
  EXPECT_EQ(door->name(), "DoorStatusFrontLeftDoorModuleExtendedInfo");
  EXPECT_EQ(door->short_name(), "DoorStatusFrontLeftDoorModule_0");
  EXPECT_EQ(door->signals()[0].name(), "WindowPositionFrontLeftPercentOpen");
  EXPECT_EQ(door->signals()[0].short_name(), "WindowPositionFrontLeftPercent_0");
  EXPECT_EQ(door->signals()[0].comment(), "0 % closed, 100 % open.");  // CM_ by the short name
  EXPECT_EQ(door->signals()[1].name(), "LockState");                   // no long name: unchanged
  EXPECT_EQ(door->signals()[1].short_name(), "LockState");
  EXPECT_EQ(door->signals()[1].value_descriptions().entries().size(), 3U);
  EXPECT_EQ(database.nodes()[0].name, "FrontLeftDoorControlModuleForBodyDomain");
  EXPECT_EQ(database.nodes()[0].short_name, "FrontLeftDoorControlModuleForB_0");
  // Senders (BO_ and BO_TX_BU_), receivers and access nodes name the node by its long name.
  EXPECT_EQ(door->senders(), (std::vector<std::string>{"FrontLeftDoorControlModuleForBodyDomain", "GATEWAY"}));
  EXPECT_EQ(database.find_message("GatewayDoorCommand")->signals()[0].receivers(),
            std::vector<std::string>{"FrontLeftDoorControlModuleForBodyDomain"});
  ASSERT_EQ(database.environment_variables().size(), 1U);
  EXPECT_EQ(database.environment_variables()[0].name, "EnvDoorLockRequestFromDiagnosticTester");
  EXPECT_EQ(database.environment_variables()[0].short_name, "EnvDoorLockRequestFromDiagnos_0");
  EXPECT_EQ(database.environment_variables()[0].access_nodes,
            std::vector<std::string>{"FrontLeftDoorControlModuleForBodyDomain"});
}

// What a mapping or a script looks up: the long name, and (for files and habits that use the
// truncated one) the short name still finds the same object.
TEST(LongName, LookupsFindTheLongNameAndStillTheShortOne) {
  const LoadResult result = load_file(data_file("long_names.dbc"));
  ASSERT_TRUE(result.ok()) << describe(result);
  const Database& database = *result.database;
  const Message* by_long = database.find_message("DoorStatusFrontLeftDoorModuleExtendedInfo");
  ASSERT_NE(by_long, nullptr);
  EXPECT_EQ(database.find_message("DoorStatusFrontLeftDoorModule_0"), by_long);
  EXPECT_EQ(database.message_index("DoorStatusFrontLeftDoorModule_0"),
            database.message_index("DoorStatusFrontLeftDoorModuleExtendedInfo"));
  EXPECT_EQ(by_long->signal_index("WindowPositionFrontLeftPercentOpen"), 0U);
  EXPECT_EQ(by_long->signal_index("WindowPositionFrontLeftPercent_0"), 0U);
  EXPECT_EQ(database.find_node("FrontLeftDoorControlModuleForB_0"),
            database.find_node("FrontLeftDoorControlModuleForBodyDomain"));
  EXPECT_NE(database.find_node("FrontLeftDoorControlModuleForBodyDomain"), nullptr);
}

// Frames decode under the long names (Message::decode is by index; the names come from the objects).
TEST(LongName, EncodeAndDecodeByTheLongNames) {
  const LoadResult result = load_file(data_file("long_names.dbc"));
  ASSERT_TRUE(result.ok()) << describe(result);
  const Message& door = *result.database->find_message("DoorStatusFrontLeftDoorModuleExtendedInfo");
  std::vector<std::optional<double>> values(door.signals().size());
  values[*door.signal_index("WindowPositionFrontLeftPercentOpen")] = 100.0;
  values[*door.signal_index("LockState")] = 1.0;
  Frame frame;
  ASSERT_TRUE(door.encode(values, frame));
  EXPECT_EQ(frame.length, 2U);
  EXPECT_EQ(frame.data[0], 0xC8);
  EXPECT_EQ(frame.data[1], 0x01);
}

constexpr std::string_view long_name_header =
    "BA_DEF_ BO_ \"SystemMessageLongSymbol\" STRING ;\n"
    "BA_DEF_ SG_ \"SystemSignalLongSymbol\" STRING ;\n"
    "BA_DEF_ BU_ \"SystemNodeLongSymbol\" STRING ;\n"
    "BA_DEF_ EV_ \"SystemEnvVarLongSymbol\" STRING ;\n";  // lines 1-4

// Two objects answering to one name: a lookup could find either, so a frame could be built from
// the wrong message or a mapping wired to the wrong signal. An error at the BA_ that causes it.
TEST(LongName, TwoEqualLongNamesAreAnErrorAtTheSecond) {
  const LoadResult result = load_text(std::string(long_name_header) +
                                      "BO_ 1 Short_0: 1 A\n"
                                      "BO_ 2 Short_1: 1 A\n"
                                      "BA_ \"SystemMessageLongSymbol\" BO_ 1 \"TheLongName\";\n"
                                      "BA_ \"SystemMessageLongSymbol\" BO_ 2 \"TheLongName\";\n");
  EXPECT_FALSE(result.ok());
  EXPECT_TRUE(has_diagnostic(result, error, DiagnosticCode::long_name, 8, 1)) << describe(result);
  EXPECT_EQ(count(result, DiagnosticCode::long_name), 1U) << describe(result);
  EXPECT_NE(describe(result).find("long name 'TheLongName' of message 'Short_1' (SystemMessageLongSymbol) is also "
                                  "the long name of message 'Short_0' (line 7)"),
            std::string::npos)
      << describe(result);
}

TEST(LongName, ALongNameEqualToAnotherObjectsShortNameIsAnError) {
  const LoadResult messages = load_text(std::string(long_name_header) +
                                        "BO_ 1 Short_0: 1 A\n"
                                        "BO_ 2 Other: 1 A\n"
                                        "BA_ \"SystemMessageLongSymbol\" BO_ 1 \"Other\";\n");
  EXPECT_FALSE(messages.ok());
  EXPECT_TRUE(has_diagnostic(messages, error, DiagnosticCode::long_name, 7, 1)) << describe(messages);
  EXPECT_NE(describe(messages).find("is the name of another message of the database (line 6)"), std::string::npos)
      << describe(messages);

  const LoadResult signals = load_text(std::string(long_name_header) +
                                       "BO_ 1 M: 2 A\n"
                                       " SG_ Sig_0 : 0|8@1+ (1,0) [0|0] \"\" B\n"
                                       " SG_ Plain : 8|8@1+ (1,0) [0|0] \"\" B\n"
                                       "BA_ \"SystemSignalLongSymbol\" SG_ 1 Sig_0 \"Plain\";\n");
  EXPECT_FALSE(signals.ok());
  EXPECT_TRUE(has_diagnostic(signals, error, DiagnosticCode::long_name, 8, 1)) << describe(signals);

  const LoadResult nodes = load_text(std::string(long_name_header) +
                                     "BU_: Node_0 Node_1\n"
                                     "BO_ 1 M: 1 Node_0\n"
                                     "BA_ \"SystemNodeLongSymbol\" BU_ Node_0 \"LongNode\";\n"
                                     "BA_ \"SystemNodeLongSymbol\" BU_ Node_1 \"LongNode\";\n");
  EXPECT_FALSE(nodes.ok());
  EXPECT_TRUE(has_diagnostic(nodes, error, DiagnosticCode::long_name, 8, 1)) << describe(nodes);

  const LoadResult variables = load_text(std::string(long_name_header) +
                                         "BO_ 1 M: 1 A\n"
                                         "EV_ Env_0: 0 [0|1] \"\" 0 1 DUMMY_NODE_VECTOR0 Vector__XXX;\n"
                                         "EV_ Env_1: 0 [0|1] \"\" 0 2 DUMMY_NODE_VECTOR0 Vector__XXX;\n"
                                         "BA_ \"SystemEnvVarLongSymbol\" EV_ Env_1 \"Env_0\";\n");
  EXPECT_FALSE(variables.ok());
  EXPECT_TRUE(has_diagnostic(variables, error, DiagnosticCode::long_name, 8, 1)) << describe(variables);
}

// The same long name on signals of two different messages is fine (signal names are per message),
// and an empty long name (the BA_DEF_DEF_ default "") keeps the short name.
TEST(LongName, SignalLongNamesArePerMessageAndEmptyOnesAreIgnored) {
  const LoadResult result = load_text(std::string(long_name_header) +
                                      "BA_DEF_DEF_ \"SystemSignalLongSymbol\" \"\";\n"
                                      "BO_ 1 M: 1 A\n"
                                      " SG_ S_0 : 0|8@1+ (1,0) [0|0] \"\" B\n"
                                      "BO_ 2 N: 1 A\n"
                                      " SG_ S_1 : 0|8@1+ (1,0) [0|0] \"\" B\n"
                                      " SG_ T : 0|8@1+ (1,0) [0|0] \"\" B\n"
                                      "BA_ \"SystemSignalLongSymbol\" SG_ 1 S_0 \"Speed\";\n"
                                      "BA_ \"SystemSignalLongSymbol\" SG_ 2 S_1 \"Speed\";\n"
                                      "BA_ \"SystemSignalLongSymbol\" SG_ 2 T \"\";\n");
  ASSERT_EQ(result.error_count(), 0U) << describe(result);
  EXPECT_EQ(result.database->find_message("M")->signals()[0].name(), "Speed");
  EXPECT_EQ(result.database->find_message("N")->signals()[0].name(), "Speed");
  EXPECT_EQ(result.database->find_message("N")->signals()[1].name(), "T");
}

// Multiplexing and signal groups refer to the short names in the file; they still resolve.
TEST(LongName, MultiplexValuesAndSignalGroupsStillResolveByTheShortNames) {
  const LoadResult result = load_text(std::string(long_name_header) +
                                      "BO_ 1 M: 2 A\n"
                                      " SG_ Selector_0 M : 0|8@1+ (1,0) [0|0] \"\" B\n"
                                      " SG_ Value_0 m1 : 8|8@1+ (1,0) [0|0] \"\" B\n"
                                      "SG_MUL_VAL_ 1 Value_0 Selector_0 1-1;\n"
                                      "SIG_GROUP_ 1 Group 1 : Selector_0 Value_0;\n"
                                      "BA_ \"SystemSignalLongSymbol\" SG_ 1 Selector_0 \"SelectorWithALongName\";\n"
                                      "BA_ \"SystemSignalLongSymbol\" SG_ 1 Value_0 \"ValueWithALongName\";\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_EQ(result.warning_count(), 0U) << describe(result);
  const Message& message = result.database->messages()[0];
  EXPECT_EQ(message.signals()[1].multiplexer_index(), 0U);
  EXPECT_EQ(message.signal_groups()[0].signal_names,
            (std::vector<std::string>{"SelectorWithALongName", "ValueWithALongName"}));
}

}  // namespace
}  // namespace hilemu::dbc

namespace hilemu::dbc {
namespace {

// --- What Vector's tools and J1939/CAN FD databases write (an audit against cantools' test files) --

// Vector's tools may write a STRING attribute's value as a bare word (cantools issue 392): one such
// line refused the whole database. It is the string, with a warning at the word.
TEST(VectorDetails, AnUnquotedStringAttributeValueIsThatString) {
  const LoadResult result = test::load_text(
      "VERSION \"\"\nBU_: Node\nBO_ 1 M: 1 Node\n SG_ S : 0|8@1+ (1,0) [0|255] \"\" Node\n"
      "BA_DEF_ BO_ \"MessageText\" STRING ;\nBA_DEF_DEF_ \"MessageText\" \"\";\n"
      "BA_ \"MessageText\" BO_ 1 MessageValue3;\n");
  ASSERT_TRUE(result.ok()) << test::describe(result);
  EXPECT_TRUE(test::has_diagnostic(result, Severity::warning, DiagnosticCode::unquoted_string, 7, 25));
  const AttributeValue* value = result.database->attribute(*result.database->find_message("M"), "MessageText");
  ASSERT_NE(value, nullptr);
  EXPECT_EQ(value->text, "MessageValue3");
}

// A value-table entry names a raw value, which the signal's [minimum, maximum] need not contain ("Init"
// at raw 4094 of a [4070, 4100] degK signal whose factor is negative, cantools issue 636): given by its
// raw bits it is encoded as it is, and a multiplexer given so selects its signals.
TEST(VectorDetails, ASignalGivenByItsRawBitsIsEncodedOutsideItsRangeAndSelectsAsAMultiplexer) {
  const LoadResult result = test::load_text(
      "VERSION \"\"\nBU_: Node\nBO_ 496 M: 2 Node\n SG_ Temperature : 0|12@1+ (-0.01,4100) [4070|4100] \"degK\" Node\n"
      "BO_ 497 X: 2 Node\n SG_ Mode M : 0|4@1+ (1,0) [0|3] \"\" Node\n SG_ Value m15 : 8|8@1+ (1,0) [0|255] \"\" "
      "Node\n");
  ASSERT_TRUE(result.ok()) << test::describe(result);
  const Message& message = *result.database->find_message("M");
  std::vector<std::optional<double>> values(message.signals().size());
  values[0] = 4100.0 - 0.01 * 4094;  // "Init": 4059.06 degK, outside the range
  Frame frame;
  EXPECT_EQ(message.encode(values, frame).status, EncodeStatus::out_of_range);
  std::vector<std::optional<std::uint64_t>> raw(message.signals().size());
  raw[0] = 4094;
  EncodeOptions options;
  options.raw_values = raw;
  ASSERT_TRUE(message.encode(values, frame, options));
  EXPECT_EQ(frame.data[0], 0xFE);
  EXPECT_EQ(frame.data[1], 0x0F);

  const Message& multiplexed = *result.database->find_message("X");
  std::vector<std::optional<double>> mux_values(multiplexed.signals().size());
  mux_values[1] = 7.0;
  std::vector<std::optional<std::uint64_t>> mux_raw(multiplexed.signals().size());
  mux_raw[0] = 15;  // beyond [0, 3]: selects Value
  options.raw_values = mux_raw;
  ASSERT_TRUE(multiplexed.encode(mux_values, frame, options));
  EXPECT_EQ(frame.data[0], 0x0F);
  EXPECT_EQ(frame.data[1], 7U);
}

// A CAN FD frame has one of the DLC's lengths: a 10-byte FD message is sent as 12 bytes (it was
// encoded as 10, a frame no bus carries and hilemu's own decode refused), and decodes from them. A
// message longer than 8 bytes whose own VFrameFormat is not CAN FD (a J1939 parameter group, carried
// in several frames by the transport protocol) is not CAN FD, with a warning, and is not encoded.
TEST(VectorDetails, AnFdMessageOfAnOddLengthIsSentInTheNextFdLengthAndAJ1939GroupIsNotFd) {
  const LoadResult result = test::load_text(
      "VERSION \"\"\nBU_: Node\nBO_ 2164195840 TestMessage2: 10 Node\n SG_ Signal4 : 64|8@1+ (1,0) [0|255] \"\" Node\n"
      "BO_ 2633939198 GTFI: 22 Node\n SG_ Byte0 : 0|8@1+ (1,0) [0|255] \"\" Node\n"
      "BA_DEF_ BO_ \"VFrameFormat\" ENUM \"StandardCAN\",\"ExtendedCAN\",\"reserved\",\"J1939PG\";\n"
      "BA_DEF_DEF_ \"VFrameFormat\" \"StandardCAN\";\nBA_ \"VFrameFormat\" BO_ 2633939198 3;\n");
  ASSERT_TRUE(result.ok()) << test::describe(result);
  const Message& fd = *result.database->find_message("TestMessage2");
  EXPECT_TRUE(fd.is_fd());
  std::vector<std::optional<double>> values(fd.signals().size());
  values[0] = 0x5A;
  Frame frame;
  ASSERT_TRUE(fd.encode(values, frame));
  EXPECT_TRUE(frame.fd);
  EXPECT_EQ(frame.length, 12U);
  EXPECT_EQ(frame.data[8], 0x5A);
  std::vector<double> decoded(fd.signals().size());
  std::vector<SignalState> states(fd.signals().size());
  ASSERT_TRUE(fd.decode(frame, decoded, states));
  EXPECT_EQ(decoded[0], 0x5A);

  const Message& group = *result.database->find_message("GTFI");
  EXPECT_FALSE(group.is_fd());
  EXPECT_TRUE(test::has_diagnostic(result, Severity::warning, DiagnosticCode::questionable_message, 9, 1));
}

}  // namespace
}  // namespace hilemu::dbc
