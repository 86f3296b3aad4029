// Reading what a replay feeds the session (label unit): the tick assignment rule of plain logs,
// and every kind of bad input reported with file:line[:column], stopping at the first problem or,
// lenient, skipping and listing each one.

#include <string>

#include <gtest/gtest.h>

#include "can/candump_format.hpp"
#include "tests/hilemu/core_support.hpp"
#include "tests/hilemu/replay_support.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/replay_input.hpp"

namespace hilemu::hil {
namespace {

using testing::ScratchDirectory;
using testing::vehicle_database;

std::string line(const std::string& stamp, const Frame& frame) {
  return "(" + stamp + ") vcan0 " + can::format_cansend_frame(frame) + "\n";
}

Frame steering(std::uint64_t counter) {
  return testing::input_frame("DRIVER_STEERING", {{"SteeringWheelAngleCommand", 3.0}}, counter);
}

std::string error_of(const std::filesystem::path& log, const ReplayReadOptions& options = {}) {
  try {
    read_plain_log(log, vehicle_database(), 1'000'000, options);
  } catch (const ReplayError& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(PlainLog, AFrameStampedInTheStepBeforeTickNsDeadlineIsAppliedInTickN) {
  ScratchDirectory directory("plain-ticks");
  const auto log = directory / "in.log";
  // Relative to the first frame: 0, 0.5 ms, exactly 1 ms, 1.001 ms, 3.999 ms.
  testing::write_file(log, line("1700000000.250000", steering(0)) + line("1700000000.250500", steering(1)) +
                               line("1700000000.251000", steering(2)) + line("1700000000.251001", steering(3)) +
                               line("1700000000.253999", steering(4)));
  const ReplayInput input = read_plain_log(log, vehicle_database(), 1'000'000, {});
  ASSERT_EQ(input.ticks.size(), 4U);
  EXPECT_EQ(input.ticks[0].tick, 0U);  // the first frame defines t(0)
  EXPECT_EQ(input.ticks[0].frame_count, 1U);
  EXPECT_EQ(input.ticks[1].tick, 1U);  // 0.5 ms and exactly 1 ms: (t(0), t(1)]
  EXPECT_EQ(input.ticks[1].frame_count, 2U);
  EXPECT_EQ(input.ticks[2].tick, 2U);  // 1.001 ms: (t(1), t(2)]
  EXPECT_EQ(input.ticks[3].tick, 4U);  // 3.999 ms: (t(3), t(4)]
  EXPECT_EQ(input.last_tick, 4U) << "the replay ends with the tick of the last frame";
  EXPECT_EQ(can::format_timestamp(input.start), "1700000000.250000");
  EXPECT_EQ(input.interfaces, std::vector<std::string>{"vcan0"});
}

TEST(PlainLog, AGarbageLineIsAnErrorWithItsLineAndColumn) {
  ScratchDirectory directory("plain-garbage");
  const auto log = directory / "in.log";
  testing::write_file(log, line("1700000000.000000", steering(0)) + "(1700000000.001000) vcan0 10G#00\n" +
                               line("1700000000.002000", steering(1)));
  const std::string error = error_of(log);
  EXPECT_NE(error.find("in.log:2:27: error: expected a CAN id in hex digits"), std::string::npos) << error;
}

TEST(PlainLog, ATruncatedLastLineIsAnErrorThatSaysSo) {
  ScratchDirectory directory("plain-truncated");
  const auto log = directory / "in.log";
  testing::write_file(log, line("1700000000.000000", steering(0)) + "(1700000000.001000) vcan0 100#00");
  const std::string error = error_of(log);
  EXPECT_NE(error.find("in.log:2: error: DRIVER_STEERING (0x100) has 1 bytes, the database says 8"), std::string::npos)
      << error;
  testing::write_file(log, line("1700000000.000000", steering(0)) + "(1700000000.00");
  const std::string cut = error_of(log);
  EXPECT_NE(cut.find("in.log:2:1: error: truncated last line (no line end)"), std::string::npos) << cut;
}

TEST(PlainLog, IdsNotInTheDatabaseAndWrongLengthsAreErrorsUnlessTheyAreToBeFedAsOnALiveBus) {
  ScratchDirectory directory("plain-dbc");
  const auto log = directory / "in.log";
  testing::write_file(log, line("1700000000.000000", steering(0)) + "(1700000000.001000) vcan0 7AB#00\n" +
                               "(1700000000.002000) vcan0 100#0011\n");
  EXPECT_NE(error_of(log).find("in.log:2: error: id 0x7AB is not in the database"), std::string::npos) << error_of(log);
  ReplayReadOptions feed;
  feed.accept_invalid_frames = true;
  const ReplayInput input = read_plain_log(log, vehicle_database(), 1'000'000, feed);
  EXPECT_EQ(input.frames.size(), 3U) << "the session sees them, counts them as unknown id and wrong length";
}

TEST(PlainLog, TimestampsGoingBackwardsAreAnError) {
  ScratchDirectory directory("plain-backwards");
  const auto log = directory / "in.log";
  testing::write_file(log, line("1700000000.005000", steering(0)) + line("1700000000.004000", steering(1)));
  EXPECT_NE(
      error_of(log).find("in.log:2:2: error: timestamp 1700000000.004000 is earlier than line 1's 1700000000.005000"),
      std::string::npos)
      << error_of(log);
}

TEST(PlainLog, LenientSkipsEveryBadLineReportsEachWithItsNumberAndReplaysTheRest) {
  ScratchDirectory directory("plain-lenient");
  const auto log = directory / "in.log";
  testing::write_file(log, line("1700000000.000000", steering(0)) + "garbage\n" + "(1700000000.001000) vcan0 7AB#00\n" +
                               line("1700000000.002000", steering(1)) + line("1700000000.001500", steering(2)) +
                               line("1700000000.003000", steering(3)));
  ReplayReadOptions lenient;
  lenient.lenient = true;
  const ReplayInput input = read_plain_log(log, vehicle_database(), 1'000'000, lenient);
  ASSERT_EQ(input.skipped.size(), 3U);
  EXPECT_NE(input.skipped[0].find("in.log:2:"), std::string::npos) << input.skipped[0];
  EXPECT_NE(input.skipped[1].find("in.log:3:"), std::string::npos) << input.skipped[1];
  EXPECT_NE(input.skipped[2].find("in.log:5:"), std::string::npos) << input.skipped[2];
  EXPECT_EQ(input.frames.size(), 3U);
  EXPECT_EQ(input.last_tick, 3U);
}

TEST(PlainLog, AnEmptyLogIsAnError) {
  ScratchDirectory directory("plain-empty");
  const auto log = directory / "in.log";
  testing::write_file(log, "\n\n");
  EXPECT_NE(error_of(log).find("in.log: error: no frame to replay"), std::string::npos) << error_of(log);
  EXPECT_NE(error_of(directory / "missing.log").find("missing.log: error: no such file"), std::string::npos);
}

TEST(RecordingConfigFile, MissingMalformedOrIncompleteConfigsAreErrorsWithTheirPosition) {
  ScratchDirectory directory("config-errors");
  const auto file = directory / "config.toml";
  const auto error_of_config = [&file]() -> std::string {
    try {
      read_config(file);
    } catch (const RecordingError& error) {
      return error.what();
    }
    return "(no error)";
  };
  EXPECT_NE(error_of_config().find("config.toml: error: no such file"), std::string::npos) << error_of_config();
  testing::write_file(file, "format = 1\nhilemu_version = \"0.1.0\n");
  EXPECT_NE(error_of_config().find("config.toml:2:"), std::string::npos) << error_of_config();
  const std::string valid = format_config(make_recording_config(load_setup({}), {"vcan0"}));
  testing::write_file(file, valid);
  EXPECT_EQ(error_of_config(), "(no error)");
  std::string wrong_type = valid;
  wrong_type.replace(wrong_type.find("step_ns = 1000000"), 17, "step_ns = \"1 ms\"");
  testing::write_file(file, wrong_type);
  EXPECT_NE(error_of_config().find("error: 'options.step_ns' must be an integer"), std::string::npos)
      << error_of_config();
  std::string missing = valid;
  missing.erase(missing.find("speed_kmh"),
                missing.find('\n', missing.find("speed_kmh")) - missing.find("speed_kmh") + 1);
  testing::write_file(file, missing);
  EXPECT_NE(error_of_config().find("config.toml: error: missing key 'options.speed_kmh'"), std::string::npos)
      << error_of_config();
}

TEST(RecordingInput, ATicksLogThatDoesNotMatchItsInputLogIsAnErrorNamingBothFiles) {
  ScratchDirectory directory("recording-mismatch");
  const RecordingConfig config = make_recording_config(load_setup({}), {"vcan0"});
  testing::write_file(directory / "config.toml", format_config(config));
  testing::write_file(directory / "input.log", line("1700000000.000000", steering(0)));
  testing::write_file(directory / "ticks.log", "START 1700000000.000000 1000000\nR 0 1\nR 5 2\nEND 9 1\n");
  try {
    read_recording_input(directory.path(), config, {});
    ADD_FAILURE() << "no error";
  } catch (const ReplayError& error) {
    EXPECT_NE(std::string(error.what()).find("ticks.log:3: error: input.log ends after 1 lines"), std::string::npos)
        << error.what();
  }
  testing::write_file(directory / "ticks.log", "START 1700000000.000000 1000000\nR 0 1\nX 5\n");
  try {
    read_recording_input(directory.path(), config, {});
    ADD_FAILURE() << "no error";
  } catch (const ReplayError& error) {
    EXPECT_NE(std::string(error.what()).find("ticks.log:3:1: error: unknown record 'X'"), std::string::npos)
        << error.what();
  }
  testing::write_file(directory / "ticks.log", "START 1700000000.000000 1000000\nR 0 1\n");
  try {
    read_recording_input(directory.path(), config, {});
    ADD_FAILURE() << "no error";
  } catch (const ReplayError& error) {
    EXPECT_NE(std::string(error.what()).find("no END record: the recording did not end cleanly"), std::string::npos)
        << error.what();
  }
  ReplayReadOptions lenient;
  lenient.lenient = true;
  const ReplayInput input = read_recording_input(directory.path(), config, lenient);
  EXPECT_FALSE(input.ended);
  EXPECT_EQ(input.frames.size(), 1U);
}

}  // namespace
}  // namespace hilemu::hil
