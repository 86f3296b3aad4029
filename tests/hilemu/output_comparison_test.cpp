// `hilemu replay --check` compares as it replays: the first difference and the counts are those of
// comparing everything at once, a recording cut short is compared only where every file is whole,
// and what is held at any time is a few ticks' frames, not the run (an hour at 1 kHz is ~2 M frames).

#include "hil/replay/output_comparison.hpp"

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hil/replay/replay.hpp"
#include "tests/hilemu/replay_support.hpp"

namespace hilemu::hil {
namespace {

OutputRecord output(std::uint64_t tick, std::uint32_t id, std::uint8_t byte, bool final = false) {
  OutputRecord record;
  record.tick = tick;
  record.frame.id = id;
  record.frame.length = 1;
  record.frame.data[0] = byte;
  record.final = final;
  return record;
}

// Two outputs per tick, then two finish() frames: what a replay sends.
std::vector<OutputRecord> run_of(std::uint64_t ticks) {
  std::vector<OutputRecord> records;
  for (std::uint64_t tick = 0; tick < ticks; ++tick) {
    records.push_back(output(tick, 0x100, static_cast<std::uint8_t>(tick)));
    records.push_back(output(tick, 0x200, 1));
  }
  records.push_back(output(ticks - 1, 0x3F0, 9, true));
  records.push_back(output(ticks - 1, 0x3F1, 9, true));
  return records;
}

// The replay's outputs as they are sent, the recorded ones read just ahead (as replay_run does).
OutputComparison stream(const std::vector<OutputRecord>& recorded, const std::vector<OutputRecord>& replayed,
                        bool complete, std::uint64_t last_input_tick, std::size_t* most_held = nullptr) {
  OutputComparer comparer(complete);
  std::size_t next = 0;
  for (const OutputRecord& record : replayed) {
    comparer.add_replayed(record);
    while (next < recorded.size() &&
           std::make_tuple(recorded[next].final, recorded[next].tick) <= std::make_tuple(record.final, record.tick)) {
      comparer.add_recorded(recorded[next++]);
    }
    if (next < recorded.size()) comparer.add_recorded(recorded[next++]);
    if (most_held != nullptr) *most_held = std::max(*most_held, comparer.held());
  }
  while (next < recorded.size()) comparer.add_recorded(recorded[next++]);
  comparer.recorded_ended();
  return comparer.finish(last_input_tick);
}

TEST(OutputComparer, AnIdenticalHourHoldsOnlyAFewTicksOfFrames) {
  // 1 kHz for an hour is 3.6 M ticks; 200 000 ticks show the same: what is held does not grow.
  const std::vector<OutputRecord> run = run_of(200000);
  std::size_t most_held = 0;
  const OutputComparison comparison = stream(run, run, true, 199999, &most_held);
  EXPECT_TRUE(comparison.identical());
  EXPECT_EQ(comparison.compared, run.size());
  EXPECT_LE(most_held, 8U) << "the comparer must not keep the run";
}

TEST(OutputComparer, StreamingFindsTheSameFirstDifferenceAndCountsAsComparingAtOnce) {
  std::vector<OutputRecord> recorded = run_of(1000);
  std::vector<OutputRecord> replayed = recorded;
  replayed[701].frame.data[0] = 0x55;                               // tick 350, 0x200: differing
  replayed.erase(replayed.begin() + 900);                           // tick 450, 0x100: missing
  replayed.insert(replayed.begin() + 1499, output(749, 0x7FF, 0));  // extra, at the end of tick 749
  const OutputComparison streamed = stream(recorded, replayed, true, 999);
  const OutputComparison at_once = compare_outputs(recorded, replayed);
  EXPECT_EQ(streamed.differing, 1U);
  EXPECT_EQ(streamed.missing, 1U);
  EXPECT_EQ(streamed.extra, 1U);
  EXPECT_EQ(streamed.compared, at_once.compared);
  ASSERT_TRUE(streamed.first && at_once.first);
  EXPECT_EQ(streamed.first->kind, OutputDifference::Kind::differing);
  EXPECT_EQ(streamed.first->recorded->tick, 350U);
  EXPECT_EQ(at_once.first->recorded->tick, 350U);
}

TEST(OutputComparer, AReplayThatSendsNothingLikeTheRecordingStillHoldsLittle) {
  // A broken build may send other ids at other ticks: each is extra or missing, none is kept.
  std::vector<OutputRecord> recorded = run_of(50000);
  std::vector<OutputRecord> replayed;
  for (std::uint64_t tick = 0; tick < 50000; ++tick) replayed.push_back(output(tick, 0x555, 0));
  std::size_t most_held = 0;
  const OutputComparison comparison = stream(recorded, replayed, true, 49999, &most_held);
  EXPECT_EQ(comparison.extra, 50000U);
  EXPECT_EQ(comparison.missing, recorded.size());
  EXPECT_LE(most_held, 8U);
}

TEST(OutputComparer, ARecordingCutShortIsComparedOnlyWhereEveryFileIsWhole) {
  // Killed at tick 600: output.log reaches tick 600 (maybe partly), the replay runs to the input's
  // last tick 800. Ticks 0..599 are compared, the rest is neither missing nor extra.
  std::vector<OutputRecord> recorded;
  for (std::uint64_t tick = 0; tick <= 600; ++tick) recorded.push_back(output(tick, 0x100, 1));
  std::vector<OutputRecord> replayed;
  for (std::uint64_t tick = 0; tick <= 800; ++tick) {
    replayed.push_back(output(tick, 0x100, 1));
    replayed.push_back(output(tick, 0x200, 1));  // what tick 600 of output.log would have had
  }
  const OutputComparison streamed = stream(recorded, replayed, false, 800);
  EXPECT_EQ(streamed.compared, 600U);
  EXPECT_EQ(streamed.missing, 0U);
  EXPECT_EQ(streamed.extra, 600U) << "0x200 of ticks 0..599, and none after";
}

TEST(OutputLogReader, MarksTheLastFinalFramesLinesAsFinishFramesReadingOneAtATime) {
  testing::ScratchDirectory directory("output-log-reader");
  {
    std::ofstream file(directory / "output.log");
    for (int tick = 0; tick < 5; ++tick) file << "(100.00" << tick << "000) vcan0 100#01\n";
    file << "(100.004000) vcan0 3F0#02\n(100.004000) vcan0 3F1#02\n";
  }
  const std::vector<std::string> interfaces = {"vcan0"};
  SkippedLines skipped;
  OutputLogReader reader(directory / "output.log", {100, 0}, 1000000, 2, interfaces, false, skipped);
  std::vector<OutputRecord> records;
  while (auto record = reader.next()) records.push_back(*record);
  ASSERT_EQ(records.size(), 7U);
  for (std::size_t index = 0; index < 5; ++index) {
    EXPECT_FALSE(records[index].final) << index;
    EXPECT_EQ(records[index].tick, index);
    EXPECT_EQ(records[index].line, index + 1);
  }
  EXPECT_TRUE(records[5].final);
  EXPECT_TRUE(records[6].final);
  EXPECT_EQ(records[6].tick, 4U);
}

}  // namespace
}  // namespace hilemu::hil
