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

TEST(TimeOrderedFrames, AFrameFurtherBackThanTheWindowComesOutAtOnceMarkedLate) {
  std::istringstream input(line("10.000000") + line("10.010000") + line("10.004000") + line("10.011000"));
  const auto reader = open_frame_log_reader(input, "in.log", {}, "candump");
  TimeOrderedFrames ordered(*reader, milliseconds(5));
  FrameLogRecord record;
  std::optional<TimeOrderedFrames::Late> late;
  ASSERT_TRUE(ordered.next(record, late));
  EXPECT_EQ(record.location.line, 1U) << "10.000 is settled once 10.010 (more than 5 ms later) is read";
  ASSERT_TRUE(ordered.next(record, late));
  EXPECT_EQ(record.location.line, 3U) << "6 ms before 10.010: late";
  ASSERT_TRUE(late.has_value());
  EXPECT_EQ(late->latest_time, std::chrono::nanoseconds(10'010'000'000));
  EXPECT_EQ(late->latest_location.line, 2U);
  ASSERT_TRUE(ordered.next(record, late));
  EXPECT_FALSE(late.has_value());
  EXPECT_EQ(record.location.line, 2U);
  ASSERT_TRUE(ordered.next(record, late));
  EXPECT_EQ(record.location.line, 4U);
  EXPECT_FALSE(ordered.next(record, late));
  EXPECT_EQ(ordered.reordered(), 0U) << "the late frame was not put in order";
}

TEST(TimeOrderedFrames, AZeroWindowPassesAnInOrderLogThroughAndMarksAnyStepBack) {
  const std::vector<Out> out = read_all(line("10.000000") + line("10.000000") + line("9.999999"), {});
  ASSERT_EQ(out.size(), 3U);
  EXPECT_FALSE(out[0].late);
  EXPECT_FALSE(out[1].late) << "an equal time is not back";
  EXPECT_TRUE(out[2].late);
}

// What is held is bounded whatever the log: a window holding more frames than the limit is an error at
// the frame that would exceed it, not a growing heap.
TEST(TimeOrderedFrames, HoldingMoreThanTheLimitIsAnErrorAtTheFrame) {
  std::string text;
  for (int i = 0; i < 20; ++i) text += line("10.000000");
  try {
    read_all(text, milliseconds(1), 10);
    FAIL() << "no error";
  } catch (const FrameLogError& error) {
    EXPECT_EQ(error.location()->line, 11U);
    EXPECT_NE(std::string(error.what()).find("more than 10 frames within the reorder window"), std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace hilemu::can
