// The mapping looks messages and signals up by their DBC names; with CANdb++'s long names
// (SystemMessageLongSymbol, SystemSignalLongSymbol: docs/dbc.md) the long name is the name, and the
// truncated one still resolves with a warning that names the long one (issue 13).

#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dbc/parser.hpp"
#include "hil/mapping_file.hpp"
#include "tests/hilemu/core_support.hpp"

namespace hilemu::hil {
namespace {

using ::testing::HasSubstr;

// The shipped vehicle database with long names for DRIVER_STEERING and its angle command.
const dbc::Database& long_name_database() {
  static const dbc::Database database = [] {
    std::ifstream file(testing::source_path("dbc/hilemu_vehicle.dbc"), std::ios::binary);
    std::ostringstream text;
    text << file.rdbuf()
         << "\nBA_DEF_ BO_ \"SystemMessageLongSymbol\" STRING ;\n"
            "BA_DEF_ SG_ \"SystemSignalLongSymbol\" STRING ;\n"
            "BA_ \"SystemMessageLongSymbol\" BO_ 256 \"DriverSteeringCommandFromTheTestBench\";\n"
            "BA_ \"SystemSignalLongSymbol\" SG_ 256 SteeringWheelAngleCommand "
            "\"SteeringWheelAngleCommandFromTheTestBench\";\n";
    dbc::LoadResult result = dbc::parse(text.str(), "long_names.dbc");
    EXPECT_TRUE(result.ok());
    return std::move(*result.database);
  }();
  return database;
}

std::string mapping_for(const std::string& message, const std::string& signal) {
  return "[inputs." + message + "]\ntimeout_ms = 100\ncounter = \"DRIVER_STEERING_Counter\"\n" +
         "crc = { signal = \"DRIVER_STEERING_CRC\", algorithm = \"crc8_h2f\", data_id = 0x100 }\n" + "signals." +
         signal + " = { input = \"steering_wheel_angle\", fail_safe = 0 }\n";
}

std::string all(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

TEST(MappingLongNames, TheLongNamesResolveWithoutAWord) {
  const auto result =
      parse_mapping(mapping_for("DriverSteeringCommandFromTheTestBench", "SteeringWheelAngleCommandFromTheTestBench"),
                    "test.mapping.toml", long_name_database());
  ASSERT_TRUE(result.ok()) << all(result.errors);
  EXPECT_TRUE(result.warnings.empty()) << all(result.warnings);
  EXPECT_EQ(result.mapping->inputs.at(0).message->name(), "DriverSteeringCommandFromTheTestBench");
}

// Before: the long names were not names at all ("no message 'DriverSteeringCommandFromTheTestBench'"),
// and a mapping written with the truncated names gave no hint that they are not the real ones.
TEST(MappingLongNames, TheShortNamesStillResolveWithAWarningNamingTheLongOnes) {
  const auto result = parse_mapping(mapping_for("DRIVER_STEERING", "SteeringWheelAngleCommand"), "test.mapping.toml",
                                    long_name_database());
  ASSERT_TRUE(result.ok()) << all(result.errors);
  EXPECT_EQ(result.mapping->inputs.at(0).message, long_name_database().find_message(0x100, false));
  EXPECT_THAT(all(result.warnings), HasSubstr("test.mapping.toml:1:"));
  EXPECT_THAT(all(result.warnings), HasSubstr("'DRIVER_STEERING' is the short name of message "
                                              "'DriverSteeringCommandFromTheTestBench' (SystemMessageLongSymbol)"));
  EXPECT_THAT(all(result.warnings), HasSubstr("'SteeringWheelAngleCommand' is the short name of signal "
                                              "'SteeringWheelAngleCommandFromTheTestBench' (SystemSignalLongSymbol)"));
}

}  // namespace
}  // namespace hilemu::hil
