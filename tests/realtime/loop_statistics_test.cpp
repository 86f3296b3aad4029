// The summary is what the user reads on exit and in the status frame: it must carry the counters
// and the latency figures in microseconds, and treat a clock that reads "early" as zero latency
// rather than as a huge unsigned number.

#include "realtime/loop_statistics.hpp"

#include <gtest/gtest.h>

#include <chrono>

namespace hilemu::realtime {
namespace {

using namespace std::chrono_literals;

TEST(LoopStatistics, NegativeDurationsCountAsZeroNotAsHugeValues) {
  LoopStatistics statistics;
  statistics.record_tick(true, -5us, -1ns);
  const TimingSummary summary = statistics.summary();
  EXPECT_EQ(summary.ticks, 1u);
  EXPECT_EQ(summary.wake_latency.max, 0u);
  EXPECT_EQ(summary.compute_time.max, 0u);
}

TEST(LoopStatistics, CountersAccumulate) {
  LoopStatistics statistics;
  statistics.record_tick(true, 10us, 2us);
  statistics.record_tick(true, 30us, 4us);
  statistics.record_tick(false, 700us, 1us);  // a catch-up tick: late, but not a wake-up
  statistics.record_overrun();
  statistics.record_skipped(3);
  statistics.record_skipped(2);
  const TimingSummary summary = statistics.summary();
  EXPECT_EQ(summary.ticks, 3u);
  EXPECT_EQ(summary.overruns, 1u);
  EXPECT_EQ(summary.skipped_ticks, 5u);
  EXPECT_EQ(summary.wake_latency.count, 2u);
  EXPECT_EQ(summary.wake_latency.min, 10'000u);
  EXPECT_EQ(summary.wake_latency.max, 30'000u);
  EXPECT_EQ(summary.start_latency.count, 3u);
  EXPECT_EQ(summary.start_latency.max, 700'000u);
  EXPECT_EQ(summary.compute_time.max, 4'000u);
}

TEST(LoopStatistics, FormattedSummaryShowsCountersAndMicroseconds) {
  LoopStatistics statistics;
  for (int i = 0; i < 100; ++i) {
    statistics.record_tick(true, std::chrono::microseconds(40), std::chrono::microseconds(3));
  }
  statistics.record_tick(true, 912us, 3us);
  statistics.record_overrun();
  const std::string text = format_timing_summary(statistics.summary());
  EXPECT_NE(text.find("ticks 101, overruns 1, skipped 0"), std::string::npos) << text;
  // 40 us is reported within the histogram's 1/256 precision: 40.0 us .. 40.2 us.
  EXPECT_NE(text.find("wake-up latency us: min 40.0 p50 40."), std::string::npos) << text;
  EXPECT_NE(text.find("max 912.0"), std::string::npos) << text;
  EXPECT_NE(text.find("start latency us:   min 40.0"), std::string::npos) << text;
  EXPECT_NE(text.find("compute time us:    min 3.0"), std::string::npos) << text;
}

}  // namespace
}  // namespace hilemu::realtime
