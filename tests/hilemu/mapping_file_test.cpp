// The mapping file as a user writes it: every mistake is reported with file, line, column, the
// message and signal concerned, and the closest existing names.

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/hilemu/core_support.hpp"
#include "hil/mapping/diagnostics.hpp"
#include "hil/mapping_file.hpp"

namespace hilemu::hil {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::vehicle_database;

MappingLoadResult parse(const std::string& text) {
  return parse_mapping(text, "test.mapping.toml", vehicle_database());
}

std::string all_errors(const MappingLoadResult& result) {
  std::string text;
  for (const auto& error : result.errors) text += error + "\n";
  return text;
}

const std::string steering_input = R"(
[inputs.DRIVER_STEERING]
timeout_ms = 100
counter = "DRIVER_STEERING_Counter"
crc = { signal = "DRIVER_STEERING_CRC", algorithm = "crc8_h2f", data_id = 0x100 }
signals.SteeringWheelAngleCommand = { input = "steering_wheel_angle", fail_safe = 0 }
)";

TEST(MappingFile, TheShippedMappingLoadsWithoutErrorsOrWarnings) {
  const auto result = load_mapping(testing::source_path("dbc/hilemu_vehicle.mapping.toml"), vehicle_database());
  ASSERT_TRUE(result.ok()) << all_errors(result);
  EXPECT_TRUE(result.warnings.empty());
  EXPECT_EQ(result.mapping->inputs.size(), 4U);
  EXPECT_EQ(result.mapping->outputs.size(), 7U);
  const OutputMapping* status = result.mapping->find_output("EMULATOR_STATUS");
  ASSERT_NE(status, nullptr);
  EXPECT_EQ(status->pages.size(), 3U) << "Timing, ReceiveErrors and InputHealth pages";
}

TEST(MappingFile, AMinimalMappingResolvesUnitsAutomatically) {
  const auto result = parse(steering_input);
  ASSERT_TRUE(result.ok()) << all_errors(result);
  const InputSignalMapping& angle = result.mapping->inputs.at(0).signals.at(0);
  EXPECT_NEAR(angle.conversion.scale, 3.141592653589793 / 180.0, 1e-15) << "deg -> rad";
  EXPECT_EQ(result.mapping->inputs.at(0).timeout, std::chrono::milliseconds(100));
}

TEST(MappingFile, UnknownMessageIsReportedAtItsLineWithTheClosestNames) {
  const auto result =
      parse("[inputs.DRIVER_STERING]\nsignals.X = { input = \"steering_wheel_angle\", fail_safe = 0 }\n");
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(all_errors(result), HasSubstr("test.mapping.toml:1:"));
  EXPECT_THAT(all_errors(result),
              HasSubstr("no message 'DRIVER_STERING' in the database (did you mean 'DRIVER_STEERING'"));
}

TEST(MappingFile, UnknownSignalNamesTheMessageAndSuggests) {
  const auto result = parse(R"([inputs.DRIVER_STEERING]
timeout_ms = 100
signals.SteeringWheelAngleComand = { input = "steering_wheel_angle", fail_safe = 0 }
)");
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(all_errors(result), HasSubstr("test.mapping.toml:3:9: error: [inputs.DRIVER_STEERING]: no signal "
                                            "'SteeringWheelAngleComand' in DRIVER_STEERING (0x100) (did you mean "
                                            "'SteeringWheelAngleCommand'"));
}

TEST(MappingFile, UnknownModelInputSuggestsTheClosest) {
  const auto result = parse(R"([inputs.DRIVER_STEERING]
signals.SteeringWheelAngleCommand = { input = "steering_wheel_angel", fail_safe = 0 }
)");
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(all_errors(result), HasSubstr("test.mapping.toml:2:"));
  EXPECT_THAT(all_errors(result), HasSubstr("signal 'SteeringWheelAngleCommand': no model input 'steering_wheel_angel' "
                                            "(did you mean 'steering_wheel_angle'"));
}

TEST(MappingFile, UnknownOutputSuggestsModelOutputsAndStatusQuantities) {
  const auto result = parse(steering_input + R"(
[outputs.YAW_ACCEL]
signals.YawRate = "yaw_rat"
[outputs.EMULATOR_STATUS]
signals.BadCrcCount = "status.bad_crc_cont"
signals.InputTimeoutDriverSteering = "status.input_timeout.DRIVER_STEERNG"
)");
  ASSERT_FALSE(result.ok());
  const std::string errors = all_errors(result);
  EXPECT_THAT(errors, HasSubstr("[outputs.YAW_ACCEL] signal 'YawRate': no output 'yaw_rat' (did you mean 'yaw_rate'"));
  EXPECT_THAT(errors, HasSubstr("no output 'status.bad_crc_cont' (did you mean 'status.bad_crc_count'"));
  EXPECT_THAT(errors, HasSubstr("(did you mean 'status.input_timeout.DRIVER_STEERING'"));
}

TEST(MappingFile, UnitsOfDifferentDimensionsNeedAnExplicitScale) {
  const auto result = parse(R"([inputs.DRIVER_PEDALS]
signals.AcceleratorPedal = { input = "steering_wheel_angle", fail_safe = 0 }
)");
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(all_errors(result),
              HasSubstr("unit '%' of signal 'AcceleratorPedal' cannot be converted to rad (the unit of "
                        "'steering_wheel_angle'); give scale"));
  const auto explicit_scale = parse(R"([inputs.DRIVER_PEDALS]
signals.AcceleratorPedal = { input = "steering_wheel_angle", fail_safe = 0, scale = 0.001 }
)");
  EXPECT_TRUE(explicit_scale.ok()) << all_errors(explicit_scale);
}

TEST(MappingFile, UnknownKeysAreRefusedWithASuggestion) {
  const auto result = parse(R"([inputs.DRIVER_STEERING]
timout_ms = 100
signals.SteeringWheelAngleCommand = { input = "steering_wheel_angle", failsafe = 0 }
)");
  ASSERT_FALSE(result.ok());
  const std::string errors = all_errors(result);
  EXPECT_THAT(errors, HasSubstr("test.mapping.toml:2:1: error: [inputs.DRIVER_STEERING]: unknown key 'timout_ms' (did "
                                "you mean 'timeout_ms'"));
  EXPECT_THAT(errors, HasSubstr("unknown key 'failsafe' (did you mean 'fail_safe'"));
}

TEST(MappingFile, EveryInputSignalNeedsAFailSafeValue) {
  const auto result = parse(R"([inputs.DRIVER_STEERING]
signals.SteeringWheelAngleCommand = { input = "steering_wheel_angle" }
)");
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(all_errors(result), HasSubstr("signal 'SteeringWheelAngleCommand': needs 'fail_safe'"));
}

TEST(MappingFile, AFailSafeOutsideTheSignalRangeIsRefused) {
  const auto result = parse(R"([inputs.DRIVER_PEDALS]
signals.AcceleratorPedal = { input = "accelerator_pedal", fail_safe = 120 }
)");
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(all_errors(result), HasSubstr("120 is outside the signal's range [0, 100]"));
}

TEST(MappingFile, OneModelInputFedTwiceIsRefusedNamingTheFirst) {
  const auto result = parse(steering_input + R"(
[inputs.EPS_ASSIST_REQUEST]
signals.AssistTorqueRequest = { input = "steering_wheel_angle", fail_safe = 0, scale = 1 }
)");
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(all_errors(result),
              HasSubstr("model input 'steering_wheel_angle' is already fed by [inputs.DRIVER_STEERING] "
                        "signal 'SteeringWheelAngleCommand' (test.mapping.toml:6:"));
}

TEST(MappingFile, ChoiceInputsNeedValuesUnlessTheNamesMatch) {
  const auto missing = parse(R"([inputs.DRIVER_PEDALS]
signals.GearRequest = { input = "direction", fail_safe = "hold", initial = "D" }
)");
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(all_errors(missing), HasSubstr("give values"));
  const auto wrong = parse(R"([inputs.DRIVER_PEDALS]
signals.GearRequest = { input = "direction", fail_safe = "P", values = { P = "park", R = "revers", Q = "drive" } }
)");
  ASSERT_FALSE(wrong.ok());
  EXPECT_THAT(all_errors(wrong),
              HasSubstr("values.R must be one of 'park', 'reverse', 'neutral', 'drive' (did you mean "
                        "'reverse'"));
  EXPECT_THAT(all_errors(wrong), HasSubstr("'Q' is not a value name of signal 'GearRequest' nor an integer"));
}

TEST(MappingFile, CrcRulesAreChecked) {
  const auto result = parse(R"([inputs.DRIVER_STEERING]
crc = { signal = "DRIVER_STEERING_Counter", algorithm = "crc8_h2f" }
counter = { signal = "DRIVER_STEERING_Counter", max_delta = 40 }
signals.SteeringWheelAngleCommand = { input = "steering_wheel_angle", fail_safe = 0 }
[inputs.DRIVER_PEDALS]
crc = { signal = "DRIVER_PEDALS_CRC", algorithm = "crc8_autosar" }
signals.AcceleratorPedal = { input = "accelerator_pedal", fail_safe = 0 }
)");
  ASSERT_FALSE(result.ok());
  const std::string errors = all_errors(result);
  EXPECT_THAT(errors, HasSubstr("test.mapping.toml:2:"));
  EXPECT_THAT(errors, HasSubstr("CRC signal 'DRIVER_STEERING_Counter' must be 8 bits filling one payload byte"));
  EXPECT_THAT(errors, HasSubstr("counter max_delta must be an integer from 1 to 15"));
  EXPECT_THAT(errors, HasSubstr("unknown algorithm 'crc8_autosar'; expected 'crc8_h2f' or 'crc8_sae_j1850'"));
}

TEST(MappingFile, AMessageCannotBeBothReceivedAndSent) {
  const auto result = parse(steering_input + R"(
[outputs.DRIVER_STEERING]
signals.SteeringWheelAngleCommand = "steering_wheel_angle"
)");
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(all_errors(result), HasSubstr("DRIVER_STEERING (0x100) is already mapped as an input"));
}

TEST(MappingFile, TheCounterOrCrcCannotAlsoBeAValue) {
  const auto result = parse(R"([outputs.YAW_ACCEL]
counter = "YAW_ACCEL_Counter"
signals.YAW_ACCEL_Counter = "yaw_rate"
)");
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(all_errors(result), HasSubstr("signal 'YAW_ACCEL_Counter': it is the message's counter or CRC"));
}

TEST(MappingFile, TomlSyntaxErrorsHaveTheirPosition) {
  const auto result = parse("[inputs.DRIVER_STEERING\ntimeout_ms = 1\n");
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(all_errors(result), HasSubstr("test.mapping.toml:1:"));
}

TEST(MappingFile, AMissingFileSaysSo) {
  const auto result = load_mapping("/nonexistent/x.mapping.toml", vehicle_database());
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(all_errors(result), HasSubstr("/nonexistent/x.mapping.toml: error: no such file (a mapping file)"));
}

// Only a regular file is read (hilemu dbc encode --mapping linked to /dev/zero read until memory ran
// out): a device is refused at once with what it is.
TEST(MappingFile, ADeviceIsRefusedAtOnceWithWhatItIs) {
  const auto result = load_mapping("/dev/zero", vehicle_database());
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(all_errors(result), HasSubstr("/dev/zero: error: is a character device, not a regular file"));
}

TEST(MappingFile, EveryErrorIsReportedNotOnlyTheFirst) {
  const auto result = parse(R"([inputs.DRIVER_STEERING]
signals.A = { input = "steering_wheel_angle", fail_safe = 0 }
signals.B = { input = "steering_wheel_angle", fail_safe = 0 }
[outputs.YAW_ACCEL]
signals.C = "yaw_rate"
)");
  EXPECT_EQ(result.errors.size(), 3U) << all_errors(result);
}

TEST(MappingFile, AFailSafeOrInitialValueMustBeFinite) {
  for (const std::string value : {"nan", "+nan", "inf", "-inf"}) {
    const auto fail_safe = parse(
        "[inputs.DRIVER_STEERING]\ntimeout_ms = 100\n"
        "signals.SteeringWheelAngleCommand = { input = \"steering_wheel_angle\", fail_safe = " +
        value + " }\n");
    ASSERT_FALSE(fail_safe.ok()) << value;
    EXPECT_THAT(all_errors(fail_safe), HasSubstr("test.mapping.toml:3:83: error: [inputs.DRIVER_STEERING] signal "
                                                 "'SteeringWheelAngleCommand' fail_safe: 'fail_safe' must be finite"))
        << value;
    const auto initial = parse(
        "[inputs.DRIVER_STEERING]\ntimeout_ms = 100\n"
        "signals.SteeringWheelAngleCommand = { input = \"steering_wheel_angle\", fail_safe = "
        "\"hold\", initial = " +
        value + " }\n");
    ASSERT_FALSE(initial.ok()) << value;
    EXPECT_THAT(all_errors(initial), HasSubstr("test.mapping.toml:3:101: error: [inputs.DRIVER_STEERING] signal "
                                               "'SteeringWheelAngleCommand' initial: 'initial' must be finite"))
        << value;
  }
}

std::string output_with(const std::string& keys) {
  return "[outputs.YAW_ACCEL]\n" + keys + "\nsignals.YawRate = \"yaw_rate\"\n";
}

// Values that would switch a protection or a derived signal off without a word: an empty counter name
// (read as "no counter": the alive-counter check gone) and a standstill speed of 1e308 km/h (every
// frame says "standstill").
TEST(MappingFile, AnEmptyCounterNameAndAnAbsurdStandstillSpeedAreRefused) {
  EXPECT_THAT(all_errors(parse("[inputs.DRIVER_STEERING]\ncounter = \"\"\n"
                               "signals.SteeringWheelAngleCommand = { input = \"steering_wheel_angle\", fail_safe = 0 "
                               "}\n")),
              HasSubstr("test.mapping.toml:2:11: error: [inputs.DRIVER_STEERING]: counter = \"\" names no signal"));
  EXPECT_THAT(
      all_errors(parse("[model]\nstandstill_speed_kmh = 1e308\n")),
      HasSubstr("test.mapping.toml:2:24: error: [model]: standstill_speed_kmh = 1e+308 must be from 0 to 10 km/h"));
  EXPECT_THAT(all_errors(parse("[model]\nstandstill_speed_kmh = 10\n")), Not(HasSubstr("standstill_speed_kmh")));
}

// Five million bad tables in a mapping wrote 667 MB of errors: the first 100 by position are listed,
// all are counted.
TEST(MappingFile, ErrorsAreListedUpToAHundredAndAllCounted) {
  std::string text;
  for (int index = 0; index < 300; ++index) text += "[inputs.NO_SUCH_MESSAGE_" + std::to_string(index) + "]\n";
  const auto result = parse(text);
  ASSERT_FALSE(result.ok());
  ASSERT_EQ(result.errors.size(), hil::mapping::max_listed_diagnostics);
  EXPECT_EQ(result.error_count, 300U);
  EXPECT_THAT(result.errors.front(), HasSubstr("test.mapping.toml:1:"));
  EXPECT_THAT(result.errors.back(), HasSubstr("test.mapping.toml:100:"));
}

TEST(MappingFile, DurationsAreCheckedBeforeTheyBecomeNanoseconds) {
  const auto timeout = parse(
      "[inputs.DRIVER_STEERING]\ntimeout_ms = 1e13\n"
      "signals.SteeringWheelAngleCommand = { input = \"steering_wheel_angle\", fail_safe = 0 }\n");
  ASSERT_FALSE(timeout.ok());
  EXPECT_THAT(all_errors(timeout), HasSubstr("test.mapping.toml:2:14: error: [inputs.DRIVER_STEERING]: 'timeout_ms' = "
                                             "1e+13 is over the limit of 3.6e+06 ms (1 hour)"));
  const auto cycle = parse(output_with("cycle_ms = 1e13"));
  ASSERT_FALSE(cycle.ok());
  EXPECT_THAT(all_errors(cycle), HasSubstr("test.mapping.toml:2:12: error: [outputs.YAW_ACCEL]: 'cycle_ms' = 1e+13 is "
                                           "over the limit of 3.6e+06 ms (1 hour)"));
  EXPECT_THAT(all_errors(parse(output_with("cycle_ms = nan"))), HasSubstr("'cycle_ms' must be finite, not nan"));
  EXPECT_THAT(all_errors(parse(output_with("cycle_ms = 0"))), HasSubstr("'cycle_ms' = 0 must be positive"));
  EXPECT_THAT(all_errors(parse(output_with("cycle_ms = 10\nphase_ms = -1"))),
              HasSubstr("test.mapping.toml:3:12: error: [outputs.YAW_ACCEL]: 'phase_ms' = -1 must be at least 0"));
  EXPECT_THAT(all_errors(parse(output_with("cycle_ms = 10\nphase_ms = 1e300"))),
              HasSubstr("'phase_ms' = 1e+300 is over the limit of 3.6e+06 ms (1 hour)"));
  EXPECT_THAT(all_errors(parse(output_with("cycle_ms = 10\nphase_ms = 10"))),
              HasSubstr("'phase_ms' = 10 must be less than the cycle (10 ms)"));
  EXPECT_THAT(
      all_errors(parse("[inputs.DRIVER_STEERING]\ntimeout_ms = -inf\n"
                       "signals.SteeringWheelAngleCommand = { input = \"steering_wheel_angle\", fail_safe = 0 }\n")),
      HasSubstr("'timeout_ms' must be finite, not -inf"));
  // Positive but below a nanosecond: a timeout of 0 ns would keep the input in fail-safe all run.
  EXPECT_THAT(
      all_errors(parse("[inputs.DRIVER_STEERING]\ntimeout_ms = 1e-300\n"
                       "signals.SteeringWheelAngleCommand = { input = \"steering_wheel_angle\", fail_safe = 0 }\n")),
      HasSubstr("test.mapping.toml:2:14: error: [inputs.DRIVER_STEERING]: 'timeout_ms' = 1e-300 is below 1e-6 ms"));

  const auto longest = parse(
      "[inputs.DRIVER_STEERING]\ntimeout_ms = 3600000\n"
      "signals.SteeringWheelAngleCommand = { input = \"steering_wheel_angle\", fail_safe = 0 }\n" +
      output_with("cycle_ms = 3.6e6\nphase_ms = 0"));
  ASSERT_TRUE(longest.ok()) << all_errors(longest);
  EXPECT_EQ(longest.mapping->inputs.at(0).timeout, std::chrono::hours(1));
  EXPECT_EQ(longest.mapping->outputs.at(0).cycle, std::chrono::hours(1));
}

// The model-fault keys (docs/mapping.md, "Model fault"): a misspelt policy or an invalid value a
// signal cannot carry would only show the day the model faults, so they are refused at load.
TEST(MappingFile, TheModelFaultPolicyAndInvalidValuesAreCheckedWithTheirPosition) {
  const auto result = parse(steering_input + R"(
[model]
on_fault = "invalide"
[outputs.YAW_ACCEL]
signals.YawRate = { output = "yaw_rate", invalid = 400 }
signals.LateralAcceleration = { output = "lateral_acceleration", invalid = nan }
[outputs.VEHICLE_SPEED]
signals.DrivingDirection = { output = "driving_direction", invalid = "Revers" }
[outputs.EMULATOR_STATUS]
signals.BadCrcCount = { output = "status.bad_crc_count", invalid = 0 }
)");
  ASSERT_FALSE(result.ok());
  const std::string errors = all_errors(result);
  EXPECT_THAT(errors, HasSubstr("test.mapping.toml:9:12: error: [model]: on_fault 'invalide' is not 'stop' nor "
                                "'invalid' (did you mean 'invalid'?)"));
  EXPECT_THAT(errors, HasSubstr(":11:52: error: [outputs.YAW_ACCEL] signal 'YawRate': invalid = 400 cannot be "
                                "carried by signal 'YawRate' (16 bits: -327.68 to 327.67)"));
  EXPECT_THAT(errors, HasSubstr(":12:76: error: [outputs.YAW_ACCEL] signal 'LateralAcceleration': invalid must be "
                                "finite, not nan"));
  EXPECT_THAT(errors, HasSubstr("invalid 'Revers' is not a value name of signal 'DrivingDirection' (did you mean "
                                "'Reverse'?)"));
  EXPECT_THAT(errors, HasSubstr("'invalid' is only for model outputs: status quantities keep reporting"));

  const auto good = parse(steering_input + R"(
[model]
on_fault = "invalid"
[outputs.YAW_ACCEL]
signals.YawRate = { output = "yaw_rate", invalid = -327.68 }
[outputs.VEHICLE_SPEED]
signals.DrivingDirection = "driving_direction"
signals.VehicleSpeed = { output = "vehicle_speed", invalid = "0xFFFF" }
)");
  EXPECT_FALSE(good.ok()) << "a string is a value name, not a number";
  const auto fixed = parse(steering_input + R"(
[model]
on_fault = "invalid"
[outputs.YAW_ACCEL]
signals.YawRate = { output = "yaw_rate", invalid = -327.68 }
[outputs.VEHICLE_SPEED]
signals.DrivingDirection = "driving_direction"
signals.VehicleSpeed = "vehicle_speed"
)");
  ASSERT_TRUE(fixed.ok()) << all_errors(fixed);
  EXPECT_EQ(fixed.mapping->on_fault, ModelFaultPolicy::invalid);
  EXPECT_EQ(fixed.mapping->find_output("YAW_ACCEL")->pages[0].signals[0].invalid_raw, 0x8000U);
  const auto& speed_signals = fixed.mapping->find_output("VEHICLE_SPEED")->pages[0].signals;
  EXPECT_EQ(speed_signals[0].invalid_raw, 3U) << "the DBC's own value name 'Invalid' of DrivingDirection";
  EXPECT_EQ(speed_signals[1].invalid_raw, 0xFFFFU) << "no invalid value name: all ones of the 16 bits";
}

}  // namespace
}  // namespace hilemu::hil
