// Frames of a log put in time order within a window (can/time_ordered_frames.hpp): what a replay of a
// log of several buses written as they came relies on.

#include <chrono>
#include <cstdint>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "can/frame_log_formats.hpp"
#include "can/time_ordered_frames.hpp"

namespace hilemu::can {
namespace {

using std::chrono::milliseconds;

struct Out {
  std::int64_t time_us = 0;
  std::uint64_t line = 0;
  bool late = false;
  bool frame = true;
};

std::vector<Out> read_all(const std::string& text, std::chrono::nanoseconds window, std::size_t max_held = 1000) {
  std::istringstream input(text);
  const auto reader = open_frame_log_reader(input, "in.log", {}, "candump");
  TimeOrderedFrames ordered(*reader, window, max_held);
  std::vector<Out> out;
  FrameLogRecord record;
  std::optional<TimeOrderedFrames::Late> late;
  while (ordered.next(record, late)) {
    out.push_back({record.entry.timed_frame.time.count() / 1000, record.location.line, late.has_value(),
                   record.kind == FrameLogRecordKind::frame});
  }
  return out;
}

std::string line(const std::string& stamp) { return "(" + stamp + ") vcan0 123#00\n"; }

TEST(TimeOrderedFrames, FramesWithinTheWindowComeOutEarliestFirstAndEqualTimesInFileOrder) {
  const std::vector<Out> out =
      read_all(line("10.005000") + line("10.003000") + "\n" + line("10.004000") + line("10.003000"), milliseconds(5));
  // The blank line (not a frame) comes out as read, before the frames held around it.
  ASSERT_EQ(out.size(), 5U);
  EXPECT_FALSE(out[0].frame);
  EXPECT_EQ(out[0].line, 3U);
  const std::vector<std::uint64_t> lines{out[1].line, out[2].line, out[3].line, out[4].line};
  EXPECT_EQ(lines, (std::vector<std::uint64_t>{2, 5, 4, 1}));
  for (const Out& each : out) EXPECT_FALSE(each.late);
}

TEST(TimeOrderedFrames, AFrameEarlierThanOneHandedOutComesOutAtOnceMarkedLate) {
  std::istringstream input(line("10.000000") + line("10.010000") + line("9.998000") + line("10.004000") +
                           line("10.011000"));
  const auto reader = open_frame_log_reader(input, "in.log", {}, "candump");
  TimeOrderedFrames ordered(*reader, milliseconds(5));
  FrameLogRecord record;
  std::optional<TimeOrderedFrames::Late> late;
  ASSERT_TRUE(ordered.next(record, late));
  EXPECT_EQ(record.location.line, 1U) << "10.000 is settled once 10.010 (more than 5 ms later) is read";
  ASSERT_TRUE(ordered.next(record, late));
  EXPECT_EQ(record.location.line, 3U) << "9.998 comes after 10.000 was handed out: late";
  ASSERT_TRUE(late.has_value());
  EXPECT_EQ(late->applied_time, std::chrono::nanoseconds(10'000'000'000));
  EXPECT_EQ(late->applied_location.line, 1U);
  // 10.004 is 6 ms before 10.010, more than the window, but nothing later than it has gone: in order.
  const std::vector<std::uint64_t> expected{4, 2, 5};
  for (const std::uint64_t line_number : expected) {
    ASSERT_TRUE(ordered.next(record, late));
    EXPECT_FALSE(late.has_value());
    EXPECT_EQ(record.location.line, line_number);
  }
  EXPECT_FALSE(ordered.next(record, late));
  EXPECT_EQ(ordered.reordered(), 1U) << "10.004; the late frame was not put in order";
}

TEST(TimeOrderedFrames, AZeroWindowPassesAnInOrderLogThroughAndMarksAnyStepBack) {
  const std::vector<Out> out = read_all(line("10.000000") + line("10.000000") + line("9.999999"), {});
  ASSERT_EQ(out.size(), 3U);
  EXPECT_FALSE(out[0].late);
  EXPECT_FALSE(out[1].late) << "an equal time is not back";
  EXPECT_TRUE(out[2].late);
}

// One frame stamped far in the future (a bad clock, a garbled line) does not make every frame after it
// late: they are handed out as they come (the held ones are settled against it), and it comes last.
TEST(TimeOrderedFrames, OneFrameFarInTheFutureLeavesTheFramesAfterItInTheirOrder) {
  const std::vector<Out> out =
      read_all(line("10.000000") + line("5000.000000") + line("10.001000") + line("10.002000"), milliseconds(5));
  ASSERT_EQ(out.size(), 4U);
  const std::vector<std::uint64_t> lines{out[0].line, out[1].line, out[2].line, out[3].line};
  EXPECT_EQ(lines, (std::vector<std::uint64_t>{1, 3, 4, 2}));
  for (const Out& each : out) EXPECT_FALSE(each.late);
}

// What is held is bounded whatever the log: at the limit the earliest frame is handed out early, so a
// dense log in order passes whole; a frame earlier than one handed out so is late.
TEST(TimeOrderedFrames, AtTheLimitTheEarliestIsHandedOutEarlySoADenseLogInOrderPasses) {
  std::string text;
  for (int i = 0; i < 50; ++i) text += line("10.0000" + std::to_string(10 + i));
  const std::vector<Out> out = read_all(text, milliseconds(100), 10);
  ASSERT_EQ(out.size(), 50U);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].line, i + 1);
    EXPECT_FALSE(out[i].late);
  }
  const std::vector<Out> back = read_all(text + line("10.000000"), milliseconds(100), 10);
  ASSERT_EQ(back.size(), 51U);
  EXPECT_TRUE(back[41].late) << "10.000000 came after frames later than it were handed out";
}

// Without the window the first problem of a log stops the reader at once; with it, the frames read
// before a bad line come out first, so the caller finds their problems first, in file order.
TEST(TimeOrderedFrames, TheReadersErrorComesAfterTheFramesBeforeIt) {
  std::istringstream input(line("10.000000") + line("10.001000") + "garbage\n" + line("10.002000"));
  const auto reader = open_frame_log_reader(input, "in.log", {}, "candump");
  TimeOrderedFrames ordered(*reader, milliseconds(5));
  FrameLogRecord record;
  std::optional<TimeOrderedFrames::Late> late;
  ASSERT_TRUE(ordered.next(record, late));
  EXPECT_EQ(record.location.line, 1U);
  ASSERT_TRUE(ordered.next(record, late));
  EXPECT_EQ(record.location.line, 2U);
  EXPECT_THROW(ordered.next(record, late), FrameLogError);
}

}  // namespace
}  // namespace hilemu::can
