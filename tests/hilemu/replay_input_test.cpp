// Reading what a replay feeds the session (label unit): the tick assignment rule of plain logs,
// every kind of bad input reported with file:line[:column], stopping at the first problem or,
// lenient, skipping and listing each one, and the walk over the ticks a ReplayInput runs.

#include <malloc.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "can/candump_format.hpp"
#include "tests/hilemu/core_support.hpp"
#include "tests/hilemu/replay_support.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/replay_input.hpp"
#include "hil/replay/tick_walk.hpp"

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

std::string recording_error_of(const std::filesystem::path& directory, const RecordingConfig& config) {
  try {
    read_recording_input(directory, config, {});
  } catch (const ReplayError& error) {
    return error.what();
  }
  return "(no error)";
}

// The ticks of an input as a walk reads them (the files again, after the first pass).
std::vector<ReplayTick> ticks_of(const ReplayInput& input) {
  std::vector<ReplayTick> ticks;
  const std::unique_ptr<ReplayTickReader> reader = input.ticks->open();
  for (ReplayTick tick; reader->next(tick);) ticks.push_back(tick);
  return ticks;
}

TEST(PlainLog, AFrameStampedInTheStepBeforeTickNsDeadlineIsAppliedInTickN) {
  ScratchDirectory directory("plain-ticks");
  const auto log = directory / "in.log";
  // Relative to the first frame: 0, 0.5 ms, exactly 1 ms, 1.001 ms, 3.999 ms.
  testing::write_file(log, line("1700000000.250000", steering(0)) + line("1700000000.250500", steering(1)) +
                               line("1700000000.251000", steering(2)) + line("1700000000.251001", steering(3)) +
                               line("1700000000.253999", steering(4)));
  const ReplayInput input = read_plain_log(log, vehicle_database(), 1'000'000, {});
  const std::vector<ReplayTick> ticks = ticks_of(input);
  ASSERT_EQ(ticks.size(), 4U);
  EXPECT_EQ(ticks[0].tick, 0U);  // the first frame defines t(0)
  EXPECT_EQ(ticks[0].frames.size(), 1U);
  EXPECT_EQ(ticks[1].tick, 1U);  // 0.5 ms and exactly 1 ms: (t(0), t(1)]
  EXPECT_EQ(ticks[1].frames.size(), 2U);
  EXPECT_EQ(ticks[2].tick, 2U);  // 1.001 ms: (t(1), t(2)]
  EXPECT_EQ(ticks[3].tick, 4U);  // 3.999 ms: (t(3), t(4)]
  EXPECT_EQ(input.frame_count, 5U);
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
  EXPECT_EQ(input.frame_count, 3U) << "the session sees them, counts them as unknown id and wrong length";
}

// A log of several buses written by one program as its threads hand the frames over (python-can's
// Logger over two interfaces) is a little out of time order: a replay applies its frames in the order of
// their time stamps, as they were on the buses, and says so.
TEST(PlainLog, FramesALittleOutOfTimeOrderAreAppliedInTheOrderOfTheirTimeStamps) {
  ScratchDirectory directory("plain-disorder");
  const auto log = directory / "in.log";
  // 5 ms, then 3 ms (2 ms back), 4 ms, 4 ms again, 6 ms: the two at 4 ms keep their file order.
  testing::write_file(log, line("1700000000.005000", steering(0)) + line("1700000000.003000", steering(1)) +
                               line("1700000000.004000", steering(2)) + line("1700000000.004000", steering(3)) +
                               line("1700000000.006000", steering(4)));
  const ReplayInput input = read_plain_log(log, vehicle_database(), 1'000'000, {});
  EXPECT_EQ(can::format_timestamp(input.start), "1700000000.003000") << "the earliest frame defines t(0)";
  const std::vector<ReplayTick> ticks = ticks_of(input);
  std::vector<std::uint64_t> order;
  for (const ReplayTick& tick : ticks) {
    for (const can::TimedFrame& timed : tick.frames) {
      for (std::uint64_t counter = 0; counter < 5; ++counter) {
        if (timed.frame == steering(counter)) order.push_back(counter);
      }
    }
  }
  EXPECT_EQ(order, (std::vector<std::uint64_t>{1, 2, 3, 0, 4}));
  ASSERT_EQ(ticks.size(), 4U);
  EXPECT_EQ(ticks[0].tick, 0U);
  EXPECT_EQ(ticks[1].tick, 1U);
  EXPECT_EQ(ticks[1].frames.size(), 2U);
  EXPECT_EQ(ticks[3].tick, 3U);
  ASSERT_EQ(input.warnings.size(), 1U);
  EXPECT_NE(input.warnings[0].find("in.log: 3 frames are stamped earlier than a frame before them (by at most 0.002 s"),
            std::string::npos)
      << input.warnings[0];
}

// Further back than the window (a second by default) the log is not one recording's (two logs joined?):
// a frame earlier than one already applied (applied once a frame a window later was read) is an error.
TEST(PlainLog, ATimestampEarlierThanAFrameAlreadyAppliedIsAnError) {
  ScratchDirectory directory("plain-backwards");
  const auto log = directory / "in.log";
  testing::write_file(log, line("1700000000.005000", steering(0)) + line("1700000000.006000", steering(1)) +
                               line("1700000001.500000", steering(2)) + line("1699999999.004000", steering(3)));
  const std::string error = error_of(log);
  EXPECT_NE(error.find("in.log:4:2: error: timestamp 1699999999.004000 is 1.002 s earlier than 1700000000.006000 of "
                       "a frame before it, already applied ("),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("in.log:2): the log goes back in time further than the reorder window of 1 s"),
            std::string::npos)
      << error;
  ReplayReadOptions wider;
  wider.reorder_window = std::chrono::milliseconds(2500);
  EXPECT_EQ(error_of(log, wider), "(no error)") << "a window over the 2.496 s back puts it in order";
}

// One frame stamped far ahead (a bad clock) and refused for it (--lenient) leaves the frames after it
// as they are: they are not made late by it.
TEST(PlainLog, LenientRefusesOneFrameFarAheadAndKeepsTheFramesAfterIt) {
  ScratchDirectory directory("plain-far-ahead");
  const auto log = directory / "in.log";
  std::string text = line("1700000000.000000", steering(0)) + line("1700100000.000000", steering(1));
  for (int i = 1; i <= 20; ++i) text += line(fmt::format("1700000000.{:06}", i * 1000), steering(2));
  testing::write_file(log, text);
  ReplayReadOptions lenient;
  lenient.lenient = true;
  const ReplayInput input = read_plain_log(log, vehicle_database(), 1'000'000, lenient);
  EXPECT_EQ(input.skipped.count, 1U) << "only the frame beyond the span limit";
  EXPECT_EQ(input.frame_count, 21U);
  EXPECT_EQ(input.last_tick, 20U);
}

// The first problem in the file stops the replay, as without the window: a frame with a bad id held for
// time order is checked before the garbage line after it, which the reader finds first.
TEST(PlainLog, TheFirstProblemInTheFileIsTheOneReported) {
  ScratchDirectory directory("plain-first-problem");
  const auto log = directory / "in.log";
  testing::write_file(log, line("1700000000.000000", steering(0)) + "(1700000000.001000) vcan0 7AB#00\n" +
                               line("1700000000.002000", steering(1)) + "garbage\n");
  EXPECT_NE(error_of(log).find("in.log:2: error: id 0x7AB is not in the database"), std::string::npos) << error_of(log);
}

TEST(PlainLog, WithoutAReorderWindowAnyTimestampGoingBackIsAnError) {
  ScratchDirectory directory("plain-in-order");
  const auto log = directory / "in.log";
  testing::write_file(log, line("1700000000.005000", steering(0)) + line("1700000000.004999", steering(1)));
  ReplayReadOptions in_order;
  in_order.reorder_window = std::chrono::nanoseconds(0);
  EXPECT_NE(error_of(log, in_order).find("in.log:2:2: error: timestamp 1700000000.004999 is 1e-06 s earlier"),
            std::string::npos)
      << error_of(log, in_order);
}

TEST(PlainLog, LenientSkipsEveryBadLineReportsEachWithItsNumberAndReplaysTheRest) {
  ScratchDirectory directory("plain-lenient");
  const auto log = directory / "in.log";
  testing::write_file(log, line("1700000000.000000", steering(0)) + "garbage\n" + "(1700000000.001000) vcan0 7AB#00\n" +
                               line("1700000000.002000", steering(1)) + line("1700000001.500000", steering(2)) +
                               line("1699999998.001500", steering(3)) + line("1700000001.600000", steering(4)));
  ReplayReadOptions lenient;
  lenient.lenient = true;
  const ReplayInput input = read_plain_log(log, vehicle_database(), 1'000'000, lenient);
  ASSERT_EQ(input.skipped.count, 3U);
  ASSERT_EQ(input.skipped.listed.size(), 3U);
  EXPECT_NE(input.skipped.listed[0].find("in.log:2:"), std::string::npos) << input.skipped.listed[0];
  EXPECT_NE(input.skipped.listed[1].find("in.log:3: error: id 0x7AB"), std::string::npos) << input.skipped.listed[1];
  EXPECT_NE(input.skipped.listed[2].find("in.log:6:2: error: timestamp"), std::string::npos) << input.skipped.listed[2];
  EXPECT_EQ(input.frame_count, 4U);
  EXPECT_EQ(input.last_tick, 1600U);
}

// A log of garbage is millions of bad lines: --lenient counts every one, but lists (and keeps) only the
// first SkippedLines::max_listed, so that its memory and its report do not grow with the file.
TEST(PlainLog, LenientCountsEveryBadLineButListsOnlyTheFirstThousand) {
  ScratchDirectory directory("plain-garbage");
  const auto log = directory / "in.log";
  std::string text = line("1700000000.000000", steering(0));
  for (int i = 0; i < 5000; ++i) text += "garbage\n";
  text += line("1700000000.002000", steering(1));
  testing::write_file(log, text);
  ReplayReadOptions lenient;
  lenient.lenient = true;
  const ReplayInput input = read_plain_log(log, vehicle_database(), 1'000'000, lenient);
  EXPECT_EQ(input.skipped.count, 5000U);
  ASSERT_EQ(input.skipped.listed.size(), SkippedLines::max_listed);
  EXPECT_NE(input.skipped.listed.front().find("in.log:2:"), std::string::npos) << input.skipped.listed.front();
  EXPECT_NE(input.skipped.listed.back().find("in.log:1001:"), std::string::npos) << input.skipped.listed.back();
  EXPECT_EQ(input.frame_count, 2U) << "the good lines around them are replayed";

  const testing::CommandResult replay = testing::run_hilemu("replay --lenient '" + log.string() + "' --out /dev/null");
  EXPECT_EQ(replay.status, 0) << replay.output;
  EXPECT_NE(replay.output.find("in.log:1001:"), std::string::npos);
  EXPECT_EQ(replay.output.find("in.log:1002:"), std::string::npos) << "beyond the first thousand: counted, not listed";
  EXPECT_NE(
      replay.output.find("... and 4000 more, not listed (the first 1000 are)\nhilemu replay: 5000 lines left out"),
      std::string::npos)
      << replay.output.substr(replay.output.size() - std::min<std::size_t>(replay.output.size(), 400));
}

TEST(PlainLog, FramesSpanningMoreThanTheLimitAreALocatedErrorFoundWithoutAllocatingPerTick) {
  ScratchDirectory directory("plain-jump");
  const auto log = directory / "in.log";
  // A time jump of 1.7e9 s: 1.7e12 ticks at 1 ms, 54 years of simulated time for two frames.
  testing::write_file(log, line("1000000000.000000", steering(0)) + line("2700000000.000000", steering(1)));
  const std::string error = error_of(log);
  EXPECT_NE(error.find("in.log:2:2: error: this frame is at tick 1700000000000: the log (from line 1) spans "
                       "1700000000 s of simulated time, more than the limit of 3600 s (--max-duration S to allow "
                       "more)"),
            std::string::npos)
      << error;
  ReplayReadOptions lenient;
  lenient.lenient = true;
  const ReplayInput input = read_plain_log(log, vehicle_database(), 1'000'000, lenient);
  EXPECT_EQ(input.frame_count, 1U);
  EXPECT_EQ(input.last_tick, 0U);
  ASSERT_EQ(input.skipped.count, 1U);
  EXPECT_NE(input.skipped.listed.at(0).find("in.log:2:2: error: this frame is at tick"), std::string::npos)
      << input.skipped.listed.at(0);
}

TEST(PlainLog, TheSpanLimitRefusesOneTickMoreAndAcceptsItsOwnSpan) {
  ScratchDirectory directory("plain-limit");
  const auto log = directory / "in.log";
  testing::write_file(log, line("1700000000.000000", steering(0)) + line("1700000002.000000", steering(1)));
  ReplayReadOptions options;
  options.max_ticks = 1999;
  const std::string error = error_of(log, options);
  EXPECT_NE(error.find("in.log:2:2: error: this frame is at tick 2000: the log (from line 1) spans 2 s of simulated "
                       "time, more than the limit of 1.999 s"),
            std::string::npos)
      << error;
  options.max_ticks = 2000;
  const ReplayInput input = read_plain_log(log, vehicle_database(), 1'000'000, options);
  EXPECT_EQ(input.last_tick, 2000U);
  EXPECT_EQ(max_replay_ticks({}, 1'000'000), 3'600'000U) << "the default: one hour at the step";
  EXPECT_EQ(max_ticks_of_seconds(20000, 1'000'000), 20'000'000U);
  EXPECT_THROW(max_ticks_of_seconds(std::nan(""), 1'000'000), UsageError);
  EXPECT_THROW(max_ticks_of_seconds(0, 1'000'000), UsageError);
  EXPECT_EQ(max_ticks_of_seconds(1e300, 1'000'000), std::numeric_limits<std::uint64_t>::max());
}

// Found by replay_tick_fuzzer: a line `(t) 100#85...5.010200) 100#85...` read with the interface
// '100#85...5.010200)', which then named the output lines; the candump writer refused it in the
// middle of the replay (an unlocated "output log: error"). The interface is now checked where it
// comes in, with the kernel's rule, like a recording's [[buses]] interface.
TEST(PlainLog, AnInterfaceNameTheKernelWouldRefuseIsALocatedError) {
  ScratchDirectory directory("plain-interface");
  const auto log = directory / "in.log";
  testing::write_file(log, line("1700000000.000000", steering(0)) +
                               "(1700000000.001000) 100#85000000000000005.010200) " +
                               can::format_cansend_frame(steering(1)) + "\n");
  const std::string error = error_of(log);
  EXPECT_NE(error.find("in.log:2: error: interface '100#85000000000000005.010200)' is 29 bytes long"),
            std::string::npos)
      << error;
  ReplayReadOptions lenient;
  lenient.lenient = true;
  const ReplayInput input = read_plain_log(log, vehicle_database(), 1'000'000, lenient);
  EXPECT_EQ(input.frame_count, 1U);
  EXPECT_EQ(input.interfaces, std::vector<std::string>{"vcan0"});
  // 3 bytes the kernel takes, but `(t) a#b 100#...` is no candump -l line the writer would write.
  testing::write_file(log, "(1700000000.001000) a#b " + can::format_cansend_frame(steering(1)) + "\n");
  EXPECT_NE(error_of(log).find("in.log:1: error: interface 'a#b' has a '#' or starts with '('"), std::string::npos)
      << error_of(log);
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

// Found by recording_config_fuzzer: a format-1 config (one top-level `interface`) was written back
// as `format = 1` with the format-2 [[buses]] layout, which no hilemu reads.
TEST(RecordingConfigFile, AConfigReadFromFormat1IsWrittenBackInTheCurrentFormat) {
  ScratchDirectory directory("config-format-1");
  const auto file = directory / "config.toml";
  std::string old = format_config(make_recording_config(load_setup({}), {"vcan7"}));
  old.replace(old.find("format = 2"), 10, "format = 1\ninterface = 'vcan7'");
  const std::size_t buses = old.find("[[buses]]");
  old.erase(buses, old.find("\n\n", buses) + 1 - buses);
  testing::write_file(file, old);
  const RecordingConfig read = read_config(file);
  EXPECT_EQ(read.format, 1);
  testing::write_file(file, format_config(read));
  const RecordingConfig again = read_config(file);
  EXPECT_EQ(again.format, recording_format_version);
  ASSERT_EQ(again.buses.size(), 1U);
  EXPECT_EQ(again.buses[0].interface, "vcan7");
  EXPECT_EQ(again.buses[0].name, read.buses[0].name);
}

// `log_format` names the recording's frame logs: written only when not candump (so a candump
// recording's config.toml is unchanged), read back, and any other value a located error.
TEST(RecordingConfigFile, TheLogFormatIsWrittenOnlyForBlfReadBackAndCheckedWhereItStands) {
  ScratchDirectory directory("config-log-format");
  const auto file = directory / "config.toml";
  RecordingConfig config = make_recording_config(load_setup({}), {"vcan0"});
  EXPECT_EQ(format_config(config).find("log_format"), std::string::npos);
  config.log_format = "blf";
  std::string text = format_config(config);
  testing::write_file(file, text);
  const RecordingConfig read = read_config(file);
  EXPECT_EQ(read.log_format, "blf");
  EXPECT_EQ(recording_logs(read).input, "input.blf");
  EXPECT_EQ(recording_logs(read).output, "output.blf");
  text.replace(text.find("log_format = 'blf'"), 18, "log_format = 'asc'");
  testing::write_file(file, text);
  try {
    read_config(file);
    ADD_FAILURE() << "no error";
  } catch (const RecordingError& error) {
    EXPECT_NE(std::string(error.what()).find(":6:14: error: 'log_format' is 'asc', not one of candump, blf"),
              std::string::npos)
        << error.what();
  }
}

// Found reading recording.cpp for the fuzzer: the format was narrowed to int before the check, so
// format = 4294967298 (2^32 + 2) read as format 2.
TEST(RecordingConfigFile, AFormatNumberBeyondIntIsRefusedNotTruncated) {
  ScratchDirectory directory("config-format-wide");
  const auto file = directory / "config.toml";
  std::string text = format_config(make_recording_config(load_setup({}), {"vcan0"}));
  text.replace(text.find("format = 2"), 10, "format = 4294967298");
  testing::write_file(file, text);
  try {
    read_config(file);
    ADD_FAILURE() << "no error";
  } catch (const RecordingError& error) {
    EXPECT_NE(
        std::string(error.what()).find(":2:10: error: recording format 4294967298 is not a format this hilemu reads"),
        std::string::npos)
        << error.what();
  }
}

TEST(RecordingInput, ATicksLogThatDoesNotMatchItsInputLogIsAnErrorNamingBothFiles) {
  ScratchDirectory directory("recording-mismatch");
  const RecordingConfig config = make_recording_config(load_setup({}), {"vcan0"});
  testing::write_file(directory / "config.toml", format_config(config));
  testing::write_file(directory / "input.log", line("1700000000.000000", steering(0)));
  testing::write_file(directory / "ticks.log", "START 1700000000.000000 1000000\nR 0 1\nR 5 2\nEND 9 1\n");
  EXPECT_NE(recording_error_of(directory.path(), config).find("ticks.log:3: error: input.log ends after 1 lines"),
            std::string::npos)
      << recording_error_of(directory.path(), config);
  testing::write_file(directory / "ticks.log", "START 1700000000.000000 1000000\nR 0 1\nX 5\n");
  EXPECT_NE(recording_error_of(directory.path(), config).find("ticks.log:3:1: error: unknown record 'X'"),
            std::string::npos)
      << recording_error_of(directory.path(), config);
  testing::write_file(directory / "ticks.log", "START 1700000000.000000 1000000\nR 0 1\n");
  EXPECT_NE(recording_error_of(directory.path(), config).find("no END record: the recording did not end cleanly"),
            std::string::npos)
      << recording_error_of(directory.path(), config);
  ReplayReadOptions lenient;
  lenient.lenient = true;
  const ReplayInput input = read_recording_input(directory.path(), config, lenient);
  EXPECT_FALSE(input.ended);
  EXPECT_EQ(input.frame_count, 1U);
}

// ticks.log is read line by line, not whole: a line longer than any record (a file without line ends,
// a corrupted one) is refused at its line without being kept, and --lenient passes over it; the lines
// after it are read as before, CRLF line ends included.
TEST(RecordingInput, ATicksLogLineLongerThanAnyRecordIsRefusedAtItsLineNotReadWhole) {
  ScratchDirectory directory("recording-long-line");
  const RecordingConfig config = make_recording_config(load_setup({}), {"vcan0"});
  testing::write_file(directory / "config.toml", format_config(config));
  testing::write_file(directory / "input.log", line("1700000000.000000", steering(0)));
  testing::write_file(directory / "ticks.log", "START 1700000000.000000 1000000\r\nR 0 1\n" +
                                                   std::string(4 * max_ticks_log_line_bytes, '7') + "\nEND 9 0\n");
  EXPECT_NE(recording_error_of(directory.path(), config).find("ticks.log:3:1: error: a line longer than 1024 bytes"),
            std::string::npos)
      << recording_error_of(directory.path(), config);
  ReplayReadOptions lenient;
  lenient.lenient = true;
  const ReplayInput input = read_recording_input(directory.path(), config, lenient);
  EXPECT_EQ(input.skipped.count, 1U);
  EXPECT_TRUE(input.ended) << "the END after the long line is read";
  EXPECT_EQ(input.last_tick, 9U);
  EXPECT_EQ(input.frame_count, 1U);
}

TEST(RecordingInput, ATickBeyondTheSpanLimitIsALocatedError) {
  ScratchDirectory directory("recording-span");
  const RecordingConfig config = make_recording_config(load_setup({}), {"vcan0"});
  testing::write_file(directory / "config.toml", format_config(config));
  testing::write_file(directory / "input.log", line("1700000000.000000", steering(0)));
  testing::write_file(directory / "ticks.log", "START 1700000000.000000 1000000\nR 0 1\nEND 100000000000000 0\n");
  try {
    read_recording_input(directory.path(), config, {});
    ADD_FAILURE() << "no error";
  } catch (const ReplayError& error) {
    EXPECT_NE(std::string(error.what())
                  .find("ticks.log:3:5: error: tick 100000000000000 spans 100000000000 s of simulated time, more "
                        "than the limit of 3600 s (--max-duration S to allow more)"),
              std::string::npos)
        << error.what();
  }
  for (const std::string record : {"S 5000000 10", "R 3600001 0", "T 9000000 0 0 0 0"}) {
    testing::write_file(directory / "ticks.log", "START 1700000000.000000 1000000\nR 0 1\n" + record + "\nEND 9 0\n");
    try {
      read_recording_input(directory.path(), config, {});
      ADD_FAILURE() << "no error for " << record;
    } catch (const ReplayError& error) {
      EXPECT_NE(std::string(error.what()).find("ticks.log:3:3: error: tick "), std::string::npos) << error.what();
    }
  }
  ReplayReadOptions options;
  options.max_ticks = 100'000'000'000'000;
  testing::write_file(directory / "ticks.log", "START 1700000000.000000 1000000\nR 0 1\nEND 1000000000000 0\n");
  EXPECT_EQ(read_recording_input(directory.path(), config, options).last_tick, 1'000'000'000'000U);
  // 1e14 ticks of 1 ms are 1e20 ns: however high the limit, the stamps of such ticks do not exist.
  testing::write_file(directory / "ticks.log", "START 1700000000.000000 1000000\nR 0 1\nEND 100000000000000 0\n");
  try {
    read_recording_input(directory.path(), config, options);
    ADD_FAILURE() << "no error";
  } catch (const ReplayError& error) {
    EXPECT_NE(std::string(error.what())
                  .find("ticks.log:3:5: error: tick 100000000000000 at a step of 1000000 ns "
                        "from the start 1700000000.000000 is past 9223372035.999999 s"),
              std::string::npos)
        << error.what();
  }
}

// Issue 10 point 9: time stamps are int64 nanoseconds; the sums start + tick * step once overflowed
// (undefined behaviour; negative output stamps, bogus "earlier than" errors). Every stamp the
// readers accept, and every simulated time computed from them, is checked.
TEST(TimeStamps, TheArithmeticOnStampsIsCheckedUpTo2262AndNeverOverflows) {
  const can::CandumpTimestamp last{max_timestamp_seconds, 999'999};
  EXPECT_EQ(max_timestamp_seconds, 9'223'372'035) << "what the candump reader accepts (can/candump_log.hpp)";
  EXPECT_EQ(to_nanoseconds(last), 9'223'372'035'999'999'000);
  EXPECT_THROW(to_nanoseconds({9'223'372'037, 0}), RecordingError) << "the product overflowed int64";
  EXPECT_THROW(to_nanoseconds({max_timestamp_seconds + 1, 0}), RecordingError);
  EXPECT_THROW(to_nanoseconds({-1, 0}), RecordingError);
  const can::CandumpTimestamp start{9'223'372'035, 0};
  EXPECT_EQ(tick_timestamp(start, 1'000'000, 999), (can::CandumpTimestamp{9'223'372'035, 999'000}));
  EXPECT_FALSE(simulated_time_ns(start, 1'000'000, 1000)) << "the next second is past the range";
  EXPECT_THROW(tick_timestamp(start, 1'000'000, 1000), RecordingError);
  EXPECT_THROW(tick_timestamp(start, 1'000'000, 1'854'775), RecordingError) << "the sum wrapped to negative";
  EXPECT_FALSE(simulated_time_ns({0, 0}, 1'000'000, std::numeric_limits<std::uint64_t>::max()));
  EXPECT_FALSE(simulated_time_ns({0, 0}, std::numeric_limits<std::int64_t>::max(), 2));
  EXPECT_FALSE(simulated_time_ns({0, 0}, 0, 1));
  // The nearest tick of a stamp, for any step: (since + step / 2) overflowed for a step near 2^63.
  const std::int64_t huge_step = std::numeric_limits<std::int64_t>::max();
  EXPECT_EQ(tick_of_timestamp({0, 0}, huge_step, last), 1U) << "9.2e18 ns is nearer one step than zero";
  EXPECT_EQ(tick_of_timestamp({0, 0}, 1'000'000, {0, 499}), 0U);
  EXPECT_EQ(tick_of_timestamp({0, 0}, 1'000'000, {0, 500}), 1U) << "half a step rounds up";
  EXPECT_EQ(tick_of_timestamp({5, 0}, 1'000'000, {4, 0}), std::nullopt);
  EXPECT_THROW(tick_of_timestamp({0, 0}, 0, last), RecordingError);
}

TEST(TimeStamps, AStartPast2262InTicksLogIsALocatedError) {
  for (const std::string start : {"9223372037.000000", "9223372036.000000", "18446744073709551615.000000"}) {
    const TickRecordParse parsed = parse_tick_record("START " + start + " 1000000");
    EXPECT_FALSE(parsed.record) << start;
    EXPECT_EQ(parsed.column, 7U);
    EXPECT_NE(parsed.error.find("the start time is past 9223372035.999999 s (2262-04-11"), std::string::npos)
        << parsed.error;
  }
  EXPECT_TRUE(parse_tick_record("START 9223372035.999999 1000000").record);
  const TickRecordParse step = parse_tick_record("START 1700000000.000000 9223372036854775808");
  EXPECT_FALSE(step.record) << "a step past int64 was cast to a negative step";
  EXPECT_EQ(step.column, 25U);
}

TEST(TimeStamps, APlainLogWhoseLastTickIsPast2262IsALocatedErrorNotNegativeStamps) {
  ScratchDirectory directory("plain-2262");
  const auto log = directory / "in.log";
  testing::write_file(log, line("9223372035.000000", steering(0)) + line("9223372035.500000", steering(1)));
  const ReplayInput input = read_plain_log(log, vehicle_database(), 1'000'000, {});
  EXPECT_EQ(input.last_tick, 500U);
  EXPECT_EQ(tick_timestamp(input.start, input.step_ns, input.last_tick),
            (can::CandumpTimestamp{9'223'372'035, 500'000}));
  ReplayReadOptions two_seconds;
  two_seconds.tick_count = 2000;  // --duration 2: the last output stamps would be past 2262-04-11
  const std::string error = error_of(log, two_seconds);
  EXPECT_NE(error.find("in.log:1: error: the replay's last tick 1999 at a step of 1000000 ns from the start "
                       "9223372035.000000 is past 9223372035.999999 s (2262-04-11, the end of 64-bit nanoseconds): "
                       "its output stamps cannot be written (--duration)"),
            std::string::npos)
      << error;
}

// The walk reads the input's files again (the first pass kept no frame): a log changed in between is
// refused at the block of ticks that differs, before any tick of it is applied, and so is one cut
// short; an unchanged one gives every tick the first pass counted.
TEST(PlainLog, ALogChangedBetweenTheFirstPassAndTheWalkIsRefusedAtTheBlockThatDiffers) {
  ScratchDirectory directory("plain-changed");
  const auto log = directory / "in.log";
  const auto write_log = [&log](std::uint64_t changed_tick, std::uint64_t ticks) {
    std::string text;
    for (std::uint64_t tick = 0; tick < ticks; ++tick) {
      text += line(fmt::format("{}.{:06}", 1'700'000'000 + tick / 1000, tick % 1000 * 1000),
                   steering(tick == changed_tick ? 9 : tick % 16));
    }
    testing::write_file(log, text);
  };
  write_log(99999, 3000);
  const ReplayInput input = read_plain_log(log, vehicle_database(), 1'000'000, {});
  EXPECT_EQ(input.frame_count, 3000U);
  EXPECT_EQ(ticks_of(input).size(), 3000U) << "unchanged: every tick again";

  write_log(2500, 3000);  // the third block of 1024 ticks: 2048 .. 2999
  const std::unique_ptr<ReplayTickReader> reader = input.ticks->open();
  ReplayTick tick;
  std::uint64_t handed_out = 0;
  try {
    while (reader->next(tick)) ++handed_out;
    ADD_FAILURE() << "no error";
  } catch (const ReplayError& error) {
    EXPECT_NE(std::string(error.what())
                  .find("in.log: error: the input changed while it was replayed: ticks 2048 to 2999 are not those "
                        "read first"),
              std::string::npos)
        << error.what();
  }
  EXPECT_EQ(handed_out, 2048U) << "the blocks before it, none of it";

  write_log(99999, 1000);
  try {
    ticks_of(input);
    ADD_FAILURE() << "no error for a log cut short";
  } catch (const ReplayError& error) {
    EXPECT_NE(std::string(error.what()).find("the input changed while it was replayed"), std::string::npos)
        << error.what();
  }
}

// More frames in one tick than any bus carries (the live loop drains at most 4096 a tick) are no
// drive: a log whose stamps are all equal is refused at the frame past the limit, not held whole.
TEST(PlainLog, MoreFramesStampedWithinOneTickThanAReplayAppliesIsALocatedError) {
  ScratchDirectory directory("plain-burst");
  const auto log = directory / "in.log";
  std::string text;
  for (std::size_t index = 0; index <= max_replay_frames_per_tick; ++index) {
    text += line("1700000000.000000", steering(index % 16));
  }
  text += line("1700000000.001000", steering(0));
  testing::write_file(log, text);
  EXPECT_NE(error_of(log).find("in.log:65537:2: error: more than 65536 frames stamped within tick 0"),
            std::string::npos)
      << error_of(log);
  ReplayReadOptions lenient;
  lenient.lenient = true;
  const ReplayInput input = read_plain_log(log, vehicle_database(), 1'000'000, lenient);
  EXPECT_EQ(input.skipped.count, 1U);
  EXPECT_EQ(input.frame_count, max_replay_frames_per_tick + 1);
  const std::vector<ReplayTick> ticks = ticks_of(input);
  ASSERT_EQ(ticks.size(), 2U);
  EXPECT_EQ(ticks[0].frames.size(), max_replay_frames_per_tick);
}

TEST(RecordingInput, ATickApplyingMoreFramesThanAReplayTakesIsAnErrorAndTheRecordsAfterItKeepTheirFrames) {
  ScratchDirectory directory("recording-burst");
  const RecordingConfig config = make_recording_config(load_setup({}), {"vcan0"});
  testing::write_file(directory / "config.toml", format_config(config));
  std::string frames;
  for (std::size_t index = 0; index <= max_replay_frames_per_tick; ++index) {
    frames += line("1700000000.000000", steering(index % 16));
  }
  frames += line("1700000000.002000", steering(5));
  testing::write_file(directory / "input.log", frames);
  testing::write_file(directory / "ticks.log", fmt::format("START 1700000000.000000 1000000\nR 0 {}\nR 2 1\nEND 3 0\n",
                                                           max_replay_frames_per_tick + 1));
  EXPECT_NE(
      recording_error_of(directory.path(), config)
          .find("ticks.log:2: error: tick 0 applies 65537 frames, more than the 65536 a replay takes in one tick"),
      std::string::npos)
      << recording_error_of(directory.path(), config);
  ReplayReadOptions lenient;
  lenient.lenient = true;
  const ReplayInput input = read_recording_input(directory.path(), config, lenient);
  const std::vector<ReplayTick> ticks = ticks_of(input);
  ASSERT_EQ(ticks.size(), 2U);
  EXPECT_TRUE(ticks[0].frames.empty());
  ASSERT_EQ(ticks[1].frames.size(), 1U);
  EXPECT_EQ(ticks[1].frames[0].frame, steering(5)) << "the next record takes its own frame, not one of the burst";
}

// The first pass keeps no frame and the walk a block of ticks at a time: replaying a long log costs
// the same memory as a short one. 200 000 frames (40 bytes each in the compact store that held them
// before, 8 MB; 22 MB as TimedFrames) through the first pass and a walk grow the heap by less than
// 2 MiB.
TEST(PlainLog, ALongLogIsReadAndWalkedInMemoryThatDoesNotGrowWithIt) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "ASan's allocator does not report through mallinfo2";
#else
  ScratchDirectory directory("plain-long");
  const auto log = directory / "in.log";
  {
    std::ofstream out(log, std::ios::binary);
    for (std::uint64_t tick = 0; tick < 200'000; ++tick) {
      out << line(fmt::format("{}.{:06}", 1'700'000'000 + tick / 1000, tick % 1000 * 1000), steering(tick % 16));
    }
  }
  const std::size_t before = mallinfo2().uordblks;
  std::size_t peak = before;
  const ReplayInput input = read_plain_log(log, vehicle_database(), 1'000'000, {});
  peak = std::max(peak, mallinfo2().uordblks);
  EXPECT_EQ(input.frame_count, 200'000U);
  TickWalk walk(input);
  std::uint64_t frames = 0;
  while (const std::optional<TickWalk::Step> step = walk.next()) {
    frames += step->frames.size();
    if (step->tick % 1000 == 0) peak = std::max(peak, mallinfo2().uordblks);
  }
  EXPECT_EQ(frames, 200'000U);
  EXPECT_LT(peak - before, std::size_t{2} << 20);
#endif
}

// A conversion or a replay that stops half-way leaves no half a file that looks whole (a BLF with a
// valid header and none of the frames): the output is written beside the path and renamed over it
// only when complete, so a file already there is as it was, and nothing else is left behind.
TEST(OutputFiles, ALogConvertOrReplayThatFailsLeavesTheOutputAsItWasAndNoPartialFile) {
  ScratchDirectory directory("output-whole");
  const auto log = directory / "in.log";
  testing::write_file(log, line("1700000000.000000", steering(0)) + line("1700000000.001000", steering(1)) +
                               "(1700000000.002000) vcan0 123#zz\n");
  const auto out = directory / "out.blf";
  testing::write_file(out, "before");
  const auto converted = testing::run_hilemu("log convert '" + log.string() + "' '" + out.string() + "'");
  EXPECT_EQ(converted.status, 2) << converted.output;
  EXPECT_NE(converted.output.find("in.log:3:"), std::string::npos) << converted.output;
  const auto replayed = testing::run_hilemu("replay '" + log.string() + "' --out '" + out.string() + "'");
  EXPECT_EQ(replayed.status, 2) << replayed.output;
  EXPECT_EQ(testing::read_file(out), "before");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(directory.path())) ++files;
  EXPECT_EQ(files, 2U) << "in.log and out.blf, no temporary beside them";

  testing::write_file(log, line("1700000000.000000", steering(0)));
  const auto whole = testing::run_hilemu("log convert '" + log.string() + "' '" + out.string() + "'");
  ASSERT_EQ(whole.status, 0) << whole.output;
  EXPECT_TRUE(testing::read_file(out).starts_with("LOGG")) << "replaced once whole";
}

// Only a regular file is replaced by renaming over it. A device or a FIFO (--out /dev/null; a pipe to
// another tool) is written as it is: renaming over /dev/null as root put a regular file in its place. A
// link to a regular file stays a link, its target replaced with the target's permissions.
TEST(OutputFiles, AFifoIsWrittenAsItIsAndALinkKeepsItsTargetAndItsPermissions) {
  ScratchDirectory directory("output-special");
  const auto log = directory / "in.log";
  testing::write_file(log, line("1700000000.000000", steering(0)) + line("1700000000.001000", steering(1)));
  const auto fifo = directory / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // The read end open before the replay (so that its open for writing does not wait) and read after it:
  // the few lines fit in the pipe. Had the FIFO been replaced, this end would read nothing, not hang.
  const int read_end = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(read_end, 0);
  const auto piped = testing::run_hilemu("replay '" + log.string() + "' --out '" + fifo.string() + "'");
  std::string through_pipe;
  std::array<char, 4096> buffer{};
  for (ssize_t got; (got = ::read(read_end, buffer.data(), buffer.size())) > 0;) {
    through_pipe.append(buffer.data(), static_cast<std::size_t>(got));
  }
  ::close(read_end);
  EXPECT_EQ(piped.status, 0) << piped.output;
  EXPECT_TRUE(std::filesystem::is_fifo(fifo)) << "still a FIFO";
  EXPECT_NE(through_pipe.find(") vcan0 200#"), std::string::npos) << through_pipe;

  const auto target = directory / "target.log";
  testing::write_file(target, "before");
  std::filesystem::permissions(target, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  const auto link = directory / "out.log";
  std::filesystem::create_symlink(target, link);
  const auto linked = testing::run_hilemu("log convert '" + log.string() + "' '" + link.string() + "'");
  ASSERT_EQ(linked.status, 0) << linked.output;
  EXPECT_TRUE(std::filesystem::is_symlink(link));
  EXPECT_NE(testing::read_file(target).find("vcan0"), std::string::npos) << "the target is replaced";
  EXPECT_EQ(std::filesystem::status(target).permissions(),
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);

  // A link to no file yet: the file is created whole beside where it leads, or not at all.
  const auto dangling = directory / "new.log";
  const auto missing = directory / "missing.log";
  std::filesystem::create_symlink(missing, dangling);
  testing::write_file(directory / "bad.log", line("1700000000.000000", steering(0)) + "garbage\n");
  const auto failed =
      testing::run_hilemu("log convert '" + (directory / "bad.log").string() + "' '" + dangling.string() + "'");
  EXPECT_EQ(failed.status, 2) << failed.output;
  EXPECT_FALSE(std::filesystem::exists(missing)) << "no half a file";
  const auto created = testing::run_hilemu("log convert '" + log.string() + "' '" + dangling.string() + "'");
  ASSERT_EQ(created.status, 0) << created.output;
  EXPECT_TRUE(std::filesystem::is_symlink(dangling));
  EXPECT_NE(testing::read_file(missing).find("vcan0"), std::string::npos);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(directory.path())) ++files;
  EXPECT_EQ(files, 7U) << "in.log, pipe, target.log, out.log, new.log, missing.log, bad.log: no temporary left";
}

// /dev/stdout when a shell redirected it to a file is that file, shared with the commands before and
// after: written through the stream, not replaced (which cut off what came before and after) nor reopened
// (which wrote over it).
TEST(OutputFiles, DevStdoutRedirectedToAFileIsWrittenThroughTheStream) {
  ScratchDirectory directory("output-stdout");
  const auto log = directory / "in.log";
  testing::write_file(log, line("1700000000.000000", steering(0)));
  const auto group = directory / "group.txt";
  const std::string command = "{ echo BEFORE; '" HILEMU_EXECUTABLE "' log convert '" + log.string() +
                              "' /dev/stdout --format candump 2>/dev/null; echo AFTER; } > '" + group.string() + "'";
  ASSERT_EQ(std::system(command.c_str()), 0);
  const std::string text = testing::read_file(group);
  EXPECT_TRUE(text.starts_with("BEFORE\n(1700000000.000000) vcan0 100#")) << text;
  EXPECT_TRUE(text.ends_with("\nAFTER\n")) << text;
}

// A ReplayInput built by hand (frame ids 100, 101, ... in order) and the walk over it written out,
// one step a word: "tick", "tick:[ids]" for the frames it applies, "+T" when it has timing figures,
// "(skipped N)" for the ticks passed over before it.
ReplayInput walk_input(std::uint64_t last_tick, std::vector<ReplayTick> ticks) {
  std::uint32_t id = 100;
  for (ReplayTick& tick : ticks) {
    for (can::TimedFrame& frame : tick.frames) frame.frame.id = id++;
  }
  ReplayInput input;
  input.ticks = std::make_shared<ReplayTickList>(std::move(ticks));
  input.last_tick = last_tick;
  return input;
}

// An entry of walk_input: its tick, the skip before it, timing figures or not, and how many frames.
ReplayTick entry(std::uint64_t tick, std::uint64_t skipped_before, bool timing, std::size_t frames) {
  ReplayTick made;
  made.tick = tick;
  made.skipped_before = skipped_before;
  if (timing) made.timing = TimingFigures{};
  made.frames.resize(frames);
  return made;
}

std::string walked(const ReplayInput& input) {
  std::string text;
  TickWalk walk(input);
  while (const std::optional<TickWalk::Step> step = walk.next()) {
    if (!text.empty()) text += ' ';
    if (step->skipped_before != 0) text += "(skipped " + std::to_string(step->skipped_before) + ")";
    text += std::to_string(step->tick);
    if (!step->frames.empty()) {
      text += ":[";
      for (const can::TimedFrame& frame : step->frames) {
        text += std::to_string(frame.frame.id) + (&frame == &step->frames.back() ? "]" : ",");
      }
    }
    if (step->entry != nullptr && step->entry->timing) text += "+T";
  }
  return text;
}

// The live loop drains, at each deadline, what arrived since the previous one, and runs every tick
// whether anything arrived or not: a frame reaches the session in the tick its entry names (not the
// next tick the walk happens to be at), the ticks between entries run empty, and so does the last
// tick when no frame arrived in it (a recording ends at its END tick, a plain log at --duration).
TEST(TickWalk, EachFrameIsAppliedInItsEntrysTickAndTheTicksBetweenEntriesAndTheLastTickRunEmpty) {
  const ReplayInput input = walk_input(10, {entry(0, 0, false, 1), entry(3, 0, true, 2), entry(5, 0, false, 1)});
  EXPECT_EQ(walked(input), "0:[100] 1 2 3:[101,102]+T 4 5:[103] 6 7 8 9 10");
}

// A tick the live loop skipped (an overrun: it rejoined the grid at the newest deadline) never ran:
// the session was not stepped in it, so the walk passes over it and says how many it passed over
// (the model integrates through them, and scenario inputs gives them the inputs of the tick after).
// An entry that is only a skip (no frame arrived in the tick after it) still runs that tick.
TEST(TickWalk, SkippedTicksArePassedOverAndTheEntryAfterThemRunsWithItsFrames) {
  const ReplayInput input = walk_input(12, {entry(2, 2, false, 1), entry(7, 3, false, 2), entry(10, 1, false, 0)});
  EXPECT_EQ(walked(input), "(skipped 2)2:[100] 3 (skipped 3)7:[101,102] 8 (skipped 1)10 11 12");
}

// An input with nothing to apply (a recording of an idle bus) still runs ticks 0 .. last_tick.
TEST(TickWalk, AnInputWithoutEntriesRunsEveryTickUpToTheLastOne) {
  EXPECT_EQ(walked(walk_input(3, {})), "0 1 2 3");
  EXPECT_EQ(walked(walk_input(0, {})), "0");
}

}  // namespace
}  // namespace hilemu::hil
