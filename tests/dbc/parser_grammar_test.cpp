// Every statement of the DBC grammar that real files use, each read into the database model.

#include <gtest/gtest.h>

#include "dbc/parser.hpp"
#include "dbc/text_encoding.hpp"
#include "tests/dbc/test_support.hpp"

namespace hilemu::dbc {
namespace {

using test::describe;
using test::load_text;

// One file with every construct; the tests below look at one aspect each.
constexpr std::string_view full_file = R"DBC(VERSION "1.2 test"

NS_ :
	NS_DESC_
	CM_
	BA_DEF_
	SG_MUL_VAL_

BS_: 500000 : 12,34

BU_: ECU1 ECU2 Gateway

VAL_TABLE_ OnOff 1 "On" 0 "Off" ;

BO_ 291 Standard: 8 ECU1
 SG_ Speed : 0|16@1+ (0.01,0) [0|655.35] "km/h" ECU2,Gateway
 SG_ Torque : 23|12@0- (0.5,-100) [-1124|923.5] "Nm" Vector__XXX
 SG_ Flag : 63|1@1+ (1,0) [0|1] "" ECU2

BO_ 2566844926 Extended: 8 ECU2
 SG_ Temperature : 0|8@1- (1,-40) [-40|215] "°C" ECU1

BO_ 512 Multiplexed: 8 ECU1
 SG_ Page M : 0|8@1+ (1,0) [0|255] "" ECU2
 SG_ PageA m0 : 8|16@1+ (1,0) [0|0] "" ECU2
 SG_ PageB m1 : 8|8@1+ (1,0) [0|0] "" ECU2
 SG_ SubPage m2M : 8|8@1+ (1,0) [0|0] "" ECU2
 SG_ Deep m3 : 16|8@1+ (1,0) [0|0] "" ECU2

BO_ 768 Floats: 16 ECU1
 SG_ Single : 0|32@1- (1,0) [0|0] "" ECU2
 SG_ Double : 64|64@1- (1,0) [0|0] "" ECU2

BO_ 1024 FdFrame: 64 ECU1
 SG_ Last : 504|8@1+ (1,0) [0|255] "" ECU2

BO_TX_BU_ 291 : ECU1,Gateway;

EV_ EngineMode: 0 [0|3] "" 2 7 DUMMY_NODE_VECTOR0 ECU1,ECU2;
ENVVAR_DATA_ EngineMode: 4;

CM_ "Network comment with \"quotes\"
on two lines";
CM_ BU_ ECU1 "Engine controller";
CM_ BO_ 291 "Standard frame";
CM_ SG_ 291 Speed "Vehicle speed";
CM_ EV_ EngineMode "Mode of the engine";

BA_DEF_ "BusType" STRING ;
BA_DEF_ BU_ "NodeLayer" INT 0 255;
BA_DEF_ BO_ "GenMsgCycleTime" INT 0 65535;
BA_DEF_ BO_ "GenMsgSendType" ENUM "Cyclic","Event","IfActive";
BA_DEF_ BO_ "VFrameFormat" ENUM "StandardCAN","ExtendedCAN","reserved","reserved","reserved","reserved","reserved","reserved","reserved","reserved","reserved","reserved","reserved","reserved","StandardCAN_FD","ExtendedCAN_FD";
BA_DEF_ BO_ "CANFD_BRS" ENUM "0","1";
BA_DEF_ SG_ "GenSigStartValue" HEX 0 4294967295;
BA_DEF_ SG_ "GenSigScale" FLOAT 0 100;
BA_DEF_ EV_ "EvTag" STRING ;
BA_DEF_REL_ BU_SG_REL_ "GenSigTimeoutTime" INT 0 65535;
BA_DEF_DEF_ "BusType" "CAN FD";
BA_DEF_DEF_ "NodeLayer" 1;
BA_DEF_DEF_ "GenMsgCycleTime" 100;
BA_DEF_DEF_ "GenMsgSendType" "Cyclic";
BA_DEF_DEF_ "VFrameFormat" "StandardCAN";
BA_DEF_DEF_ "CANFD_BRS" "1";
BA_DEF_DEF_ "GenSigStartValue" 0;
BA_DEF_DEF_ "GenSigScale" 1.5;
BA_DEF_DEF_ "EvTag" "";
BA_DEF_DEF_REL_ "GenSigTimeoutTime" 500;
BA_ "BusType" "CAN FD";
BA_ "NodeLayer" BU_ ECU2 3;
BA_ "GenMsgCycleTime" BO_ 291 10;
BA_ "GenMsgSendType" BO_ 291 1;
BA_ "VFrameFormat" BO_ 1024 14;
BA_ "VFrameFormat" BO_ 2566844926 1;
BA_ "GenSigStartValue" SG_ 291 Speed 1000;
BA_ "GenSigStartValue" SG_ 291 Torque 200;
BA_ "GenSigScale" SG_ 291 Speed 2.5;
BA_ "EvTag" EV_ EngineMode "tagged";
BA_REL_ "GenSigTimeoutTime" BU_SG_REL_ ECU2 SG_ 291 Speed 250;

VAL_ 291 Flag 1 "Set" 0 "Clear" ;
VAL_ EngineMode 0 "Off" 1 "Idle" 2 "Run" ;
SIG_VALTYPE_ 768 Single : 1;
SIG_VALTYPE_ 768 Double : 2;
SIG_GROUP_ 291 Dynamics 1 : Speed Torque;
SG_MUL_VAL_ 512 Deep SubPage 3-5, 7-7;
SG_MUL_VAL_ 512 SubPage Page 2-2;
)DBC";

class FullFile : public ::testing::Test {
 protected:
  void SetUp() override {
    result_ = load_text(full_file);
    ASSERT_TRUE(result_.ok()) << describe(result_);
    EXPECT_TRUE(result_.diagnostics.empty()) << describe(result_);
  }
  const Database& database() const { return *result_.database; }
  const Message& message(std::string_view name) const {
    const Message* found = database().find_message(name);
    EXPECT_NE(found, nullptr) << name;
    return *found;
  }
  LoadResult result_;
};

TEST_F(FullFile, VersionSymbolsNodesAndValueTables) {
  EXPECT_EQ(database().version(), "1.2 test");
  ASSERT_EQ(database().nodes().size(), 3U);
  EXPECT_EQ(database().nodes()[2].name, "Gateway");
  const ValueTable* table = database().find_value_table("OnOff");
  ASSERT_NE(table, nullptr);
  ASSERT_NE(table->values.find(1), nullptr);
  EXPECT_EQ(*table->values.find(1), "On");
}

TEST_F(FullFile, StandardAndExtendedIdsAreSeparatedByBit31) {
  const Message& standard = message("Standard");
  EXPECT_EQ(standard.id(), 0x123U);
  EXPECT_FALSE(standard.is_extended());
  const Message& extended = message("Extended");
  EXPECT_EQ(extended.dbc_id(), 2566844926U);
  EXPECT_EQ(extended.id(), 2566844926U - 0x80000000U);
  EXPECT_TRUE(extended.is_extended());
  EXPECT_EQ(database().find_message(0x123, false), &standard);
  EXPECT_EQ(database().find_message(extended.id(), true), &extended);
  EXPECT_EQ(database().find_message(0x123, true), nullptr) << "an extended frame with a standard message's id";
}

TEST_F(FullFile, SignalDefinitionsAreReadCompletely) {
  const Message& standard = message("Standard");
  ASSERT_EQ(standard.signals().size(), 3U);
  const Signal& torque = standard.signals()[1];
  EXPECT_EQ(torque.name(), "Torque");
  EXPECT_EQ(torque.start_bit(), 23U);
  EXPECT_EQ(torque.length(), 12U);
  EXPECT_EQ(torque.byte_order(), ByteOrder::big_endian);
  EXPECT_TRUE(torque.is_signed());
  EXPECT_EQ(torque.factor(), 0.5);
  EXPECT_EQ(torque.offset(), -100.0);
  EXPECT_EQ(torque.minimum(), -1124.0);
  EXPECT_EQ(torque.maximum(), 923.5);
  EXPECT_EQ(torque.unit(), "Nm");
  EXPECT_TRUE(torque.receivers().empty()) << "Vector__XXX means no receiver";
  EXPECT_EQ(standard.signals()[0].receivers(), (std::vector<std::string>{"ECU2", "Gateway"}));
  EXPECT_EQ(message("Extended").signals()[0].unit(),
            "\xC2\xB0"
            "C")
      << "UTF-8 bytes kept as written";
}

TEST_F(FullFile, TransmittersComeFromBoAndBoTxBu) {
  EXPECT_EQ(message("Standard").senders(), (std::vector<std::string>{"ECU1", "Gateway"}));
}

TEST_F(FullFile, CommentsForEveryObjectKindWithEscapedQuotesAndLineBreaks) {
  ASSERT_EQ(database().comments().size(), 1U);
  EXPECT_EQ(database().comments()[0], "Network comment with \"quotes\"\non two lines");
  EXPECT_EQ(database().find_node("ECU1")->comment, "Engine controller");
  EXPECT_EQ(message("Standard").comment(), "Standard frame");
  EXPECT_EQ(message("Standard").signals()[0].comment(), "Vehicle speed");
  EXPECT_EQ(database().environment_variables()[0].comment, "Mode of the engine");
}

TEST_F(FullFile, AttributeDefinitionsKeepTypeRangeAndDefault) {
  const AttributeDefinition* send_type = database().find_attribute_definition("GenMsgSendType");
  ASSERT_NE(send_type, nullptr);
  EXPECT_EQ(send_type->object_type, AttributeObjectType::message);
  EXPECT_EQ(send_type->value_type, AttributeValueType::enumeration);
  EXPECT_EQ(send_type->enum_labels, (std::vector<std::string>{"Cyclic", "Event", "IfActive"}));
  ASSERT_TRUE(send_type->default_value.has_value());
  EXPECT_EQ(send_type->default_value->text, "Cyclic");
  EXPECT_EQ(send_type->default_value->integer, 0);
  const AttributeDefinition* start = database().find_attribute_definition("GenSigStartValue");
  EXPECT_EQ(start->value_type, AttributeValueType::hex);
  EXPECT_EQ(start->maximum, 4294967295.0);
  const AttributeDefinition* timeout = database().find_attribute_definition("GenSigTimeoutTime");
  EXPECT_EQ(timeout->object_type, AttributeObjectType::node_signal);
  EXPECT_EQ(timeout->default_value->integer, 500);
}

TEST_F(FullFile, AttributeValuesResolveExplicitThenDefault) {
  EXPECT_EQ(database().attribute("BusType")->text, "CAN FD");
  EXPECT_EQ(database().bus_type(), "CAN FD");
  EXPECT_EQ(database().attribute(*database().find_node("ECU2"), "NodeLayer")->integer, 3);
  EXPECT_EQ(database().attribute(*database().find_node("ECU1"), "NodeLayer")->integer, 1) << "default";
  const Message& standard = message("Standard");
  EXPECT_EQ(database().attribute(standard, "GenMsgSendType")->text, "Event") << "ENUM index 1";
  EXPECT_EQ(database().attribute(standard.signals()[0], "GenSigScale")->number, 2.5);
  EXPECT_EQ(database().attribute(standard.signals()[1], "GenSigScale")->number, 1.5) << "default";
  EXPECT_EQ(database().attribute(database().environment_variables()[0], "EvTag")->text, "tagged");
  EXPECT_EQ(database().attribute(standard, "NoSuchAttribute"), nullptr);
  ASSERT_EQ(database().relation_attributes().size(), 1U);
  const RelationAttribute& relation = database().relation_attributes()[0];
  EXPECT_EQ(relation.node, "ECU2");
  EXPECT_EQ(relation.message_dbc_id, 291U);
  EXPECT_EQ(relation.signal, "Speed");
  EXPECT_EQ(relation.value.integer, 250);
}

TEST_F(FullFile, SchedulingAttributesAreReachableFromMessagesAndSignals) {
  const Message& standard = message("Standard");
  ASSERT_TRUE(standard.cycle_time().has_value());
  EXPECT_EQ(standard.cycle_time()->count(), 10);
  EXPECT_EQ(message("Floats").cycle_time()->count(), 100) << "BA_DEF_DEF_ default";
  EXPECT_EQ(standard.send_type(), "Event");
  EXPECT_EQ(message("Floats").send_type(), "Cyclic");
  // GenSigStartValue is raw: 1000 * 0.01 = 10 km/h; 200 * 0.5 - 100 = 0 Nm.
  EXPECT_EQ(standard.signals()[0].start_raw(), 1000U);
  EXPECT_DOUBLE_EQ(*standard.signals()[0].start_value(), 10.0);
  EXPECT_DOUBLE_EQ(*standard.signals()[1].start_value(), 0.0);
  EXPECT_DOUBLE_EQ(*standard.signals()[2].start_value(), 0.0) << "default 0";
}

TEST_F(FullFile, CanFdComesFromVFrameFormatOrTheLength) {
  EXPECT_FALSE(message("Standard").is_fd());
  EXPECT_FALSE(message("Extended").is_fd()) << "VFrameFormat ExtendedCAN";
  const Message& fd = message("FdFrame");
  EXPECT_TRUE(fd.is_fd());
  EXPECT_TRUE(fd.bitrate_switch()) << "CANFD_BRS default 1";
  EXPECT_EQ(fd.length(), 64U);
  EXPECT_TRUE(fd.signals()[0].fits_in(64));
  EXPECT_TRUE(message("Floats").is_fd()) << "16 bytes can only be CAN FD";
}

TEST_F(FullFile, ValueDescriptionsForSignalsAndEnvironmentVariables) {
  const Signal& flag = message("Standard").signals()[2];
  EXPECT_EQ(*flag.value_descriptions().find(1), "Set");
  EXPECT_EQ(flag.value_descriptions().find(2), nullptr);
  EXPECT_EQ(flag.value_descriptions().find_value("Clear"), 0);
  EXPECT_EQ(*database().environment_variables()[0].value_descriptions.find(2), "Run");
}

TEST_F(FullFile, EnvironmentVariablesWithTheirData) {
  ASSERT_EQ(database().environment_variables().size(), 1U);
  const EnvironmentVariable& variable = database().environment_variables()[0];
  EXPECT_EQ(variable.name, "EngineMode");
  EXPECT_EQ(variable.maximum, 3.0);
  EXPECT_EQ(variable.initial_value, 2.0);
  EXPECT_EQ(variable.id, 7U);
  EXPECT_EQ(variable.access_type, "DUMMY_NODE_VECTOR0");
  EXPECT_EQ(variable.access_nodes, (std::vector<std::string>{"ECU1", "ECU2"}));
  EXPECT_EQ(variable.data_size, 4U);
}

TEST_F(FullFile, SignalValueTypesSelectIeeeFloatAndDouble) {
  const Message& floats = message("Floats");
  EXPECT_EQ(floats.signals()[0].value_type(), ValueType::ieee_float);
  EXPECT_EQ(floats.signals()[1].value_type(), ValueType::ieee_double);
}

TEST_F(FullFile, SignalGroupsListTheirSignals) {
  const Message& standard = message("Standard");
  ASSERT_EQ(standard.signal_groups().size(), 1U);
  EXPECT_EQ(standard.signal_groups()[0].name, "Dynamics");
  EXPECT_EQ(standard.signal_groups()[0].signal_names, (std::vector<std::string>{"Speed", "Torque"}));
}

TEST_F(FullFile, SimpleAndExtendedMultiplexing) {
  const Message& multiplexed = message("Multiplexed");
  EXPECT_TRUE(multiplexed.is_multiplexed());
  const auto signals = multiplexed.signals();
  EXPECT_TRUE(signals[0].is_multiplexer());
  EXPECT_FALSE(signals[0].is_multiplexed());
  EXPECT_EQ(signals[1].multiplexer_index(), 0U);
  EXPECT_TRUE(signals[1].selected_by(0));
  EXPECT_FALSE(signals[1].selected_by(1));
  EXPECT_TRUE(signals[3].is_multiplexer()) << "m2M: multiplexed and a multiplexer";
  EXPECT_EQ(signals[3].multiplexer_index(), 0U);
  // SG_MUL_VAL_ moves Deep under SubPage with ranges 3-5 and 7-7.
  const Signal& deep = signals[4];
  EXPECT_EQ(deep.multiplexer_index(), 3U);
  ASSERT_EQ(deep.multiplexer_values().size(), 2U);
  EXPECT_TRUE(deep.selected_by(4));
  EXPECT_TRUE(deep.selected_by(7));
  EXPECT_FALSE(deep.selected_by(6));
}

TEST(Grammar, FileWithoutHeaderAndStatementsInAnyOrder) {
  // Generated files put comments and attributes before the messages they describe.
  const LoadResult result = load_text(
      "CM_ BO_ 16 \"described before it exists\";\n"
      "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 1000;\n"
      "BA_ \"GenMsgCycleTime\" BO_ 16 20;\n"
      "BO_ 16 Late: 2 Node\n"
      " SG_ Value : 0|16@1+ (1,0) [0|0] \"\" Node\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  const Message& late = result.database->messages()[0];
  EXPECT_EQ(late.comment(), "described before it exists");
  EXPECT_EQ(late.cycle_time()->count(), 20);
}

TEST(Grammar, WhitespaceVariantsAreAllAccepted) {
  // CRLF line ends, tabs, trailing spaces, a byte order mark and no final newline.
  const LoadResult result = load_text(
      "\xEF\xBB\xBFVERSION \"\"\r\n\r\nBU_:\tA B  \r\nBO_ 1 M: 1 A\t\r\n\tSG_ S : 0|8@1+ (1,0) [0|255] \"\"\tB   \r\n"
      "CM_ SG_ 1 S \"x\";");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_TRUE(result.diagnostics.empty()) << describe(result);
  EXPECT_EQ(result.database->messages()[0].signals()[0].receivers(), (std::vector<std::string>{"B"}));
  EXPECT_EQ(result.database->messages()[0].signals()[0].comment(), "x");
}

TEST(Grammar, NumbersInEveryWrittenForm) {
  const LoadResult result = load_text(
      "BO_ 1 M: 8 A\n"
      " SG_ S : 0|8@1+ (1.5E-3,+2.) [-1e2|1E+2] \"\" B\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  const Signal& signal = result.database->messages()[0].signals()[0];
  EXPECT_EQ(signal.factor(), 1.5e-3);
  EXPECT_EQ(signal.offset(), 2.0);
  EXPECT_EQ(signal.minimum(), -100.0);
  EXPECT_EQ(signal.maximum(), 100.0);
}

TEST(Grammar, Windows1252BytesAreKeptAndPrintableAsUtf8) {
  const LoadResult result = load_text(
      "BO_ 1 M: 1 A\n SG_ T : 0|8@1+ (1,0) [0|0] \"\xB0"
      "C\" B\nCM_ BO_ 1 \"Gr\xFC\xDF"
      "e\";\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  const Message& message = result.database->messages()[0];
  EXPECT_EQ(message.signals()[0].unit(),
            "\xB0"
            "C")
      << "stored as the file's bytes";
  EXPECT_EQ(to_utf8(message.signals()[0].unit()),
            "\xC2\xB0"
            "C");
  EXPECT_EQ(to_utf8(message.comment()),
            "Gr\xC3\xBC\xC3\x9F"
            "e");
  EXPECT_EQ(to_utf8("valid \xC3\xBC"), "valid \xC3\xBC") << "valid UTF-8 is not re-encoded";
}

TEST(Grammar, SgtypeAndOtherUnmodelledStatementsAreSkippedCleanly) {
  const LoadResult result = load_text(
      "SGTYPE_ Speed : 16@1+ (0.1,0) [0|100] \"km/h\" 0, Table;\n"
      "SIG_TYPE_REF_ 1 S : Speed;\n"
      "BA_DEF_SGTYPE_ \"X\" INT 0 1;\n"
      "CAT_DEF_ 1 Cat 0;\n"
      "BO_ 1 M: 1 A\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" B\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_EQ(test::count(result, DiagnosticCode::unsupported_statement), 4U) << describe(result);
  EXPECT_TRUE(test::has_diagnostic(result, Severity::warning, DiagnosticCode::unsupported_statement, 1, 1));
  EXPECT_EQ(result.database->messages().size(), 1U) << "content after them is read";
}

TEST(Grammar, EmptyFileIsAnEmptyDatabase) {
  const LoadResult result = load_text("");
  ASSERT_TRUE(result.ok());
  EXPECT_TRUE(result.database->messages().empty());
}

TEST(Grammar, MessageWithoutSenderAndSignalWithoutReceivers) {
  const LoadResult result = load_text("BO_ 1 M: 1\n SG_ S : 0|8@1+ (1,0) [0|0] \"\"\n");
  ASSERT_TRUE(result.ok()) << describe(result);
  EXPECT_TRUE(result.database->messages()[0].senders().empty());
  EXPECT_TRUE(result.database->messages()[0].signals()[0].receivers().empty());
}

}  // namespace
}  // namespace hilemu::dbc
