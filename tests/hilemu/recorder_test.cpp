// The recorder of `hilemu run --record` (label unit, no kernel CAN): what it writes, that the
// loop thread never allocates for it, that a full ring is counted and said instead of silently
// losing frames, and that a live run recorded on an in-process bus replays to identical bytes.

#include <chrono>
#include <filesystem>
#include <optional>
#include <thread>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "can/candump_format.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/hilemu/core_support.hpp"
#include "tests/hilemu/replay_support.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/replay_input.hpp"

namespace hilemu::hil {
namespace {

using namespace std::chrono_literals;
using testing::input_frame;
using testing::ScratchDirectory;

RecordingConfig shipped_config() { return make_recording_config(load_setup({}), {"vcan0"}); }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    lines.push_back(text.substr(start, end - start));
    start = end == std::string::npos ? text.size() : end + 1;
  }
  return lines;
}

can::TimedFrame steering(double angle, std::uint64_t counter, std::int64_t kernel_ns) {
  return {input_frame("DRIVER_STEERING", {{"SteeringWheelAngleCommand", angle}}, counter),
          {},
          std::chrono::nanoseconds(kernel_ns)};
}

TEST(Recorder, WritesCanplayerLinesTheTicksTheyWereAppliedInSkippedTicksTimingAndTheEnd) {
  ScratchDirectory directory("recorder-files");
  RecorderOptions options;
  options.directory = directory.path();
  Recorder recorder(options, shipped_config());
  auto session = testing::make_session();
  const std::vector<can::TimedFrame> first{steering(10.0, 0, 1'700'000'000'000'400'000)};
  const std::vector<can::TimedFrame> second{steering(11.0, 1, 1'700'000'000'010'300'000),
                                            steering(12.0, 2, 1'700'000'000'010'900'000)};
  const TimingFigures timing{12e-6, 34e-6, 2, 4};
  for (std::uint64_t tick : {0, 1, 2, 7, 8}) {
    std::span<const can::TimedFrame> received;
    if (tick == 0) received = first;
    if (tick == 7) received = second;
    if (tick == 7) session->set_timing(timing);
    const auto sent = session->tick(tick, received);
    recorder.on_tick(tick, received, sent, tick == 7 ? &timing : nullptr);
  }
  recorder.on_finish(8, session->finish());
  const RecorderStatistics statistics = recorder.stop("signal");

  EXPECT_EQ(statistics.frames_received, 3U);
  EXPECT_EQ(statistics.ticks, 5U);
  EXPECT_EQ(statistics.dropped_ticks, 0U);
  // input.log: exactly candump -l, the kernel stamps to the microsecond, nothing canplayer would not read.
  const auto input = lines_of(testing::read_file(directory / "input.log"));
  ASSERT_EQ(input.size(), 3U);
  EXPECT_EQ(input[0], "(1700000000.000400) vcan0 " + can::format_cansend_frame(first[0].frame));
  EXPECT_EQ(input[2], "(1700000000.010900) vcan0 " + can::format_cansend_frame(second[1].frame));
  // ticks.log: ticks 3..6 never ran (an overrun), the timing figures before tick 7 read back exactly.
  const auto ticks = lines_of(testing::read_file(directory / "ticks.log"));
  ASSERT_GE(ticks.size(), 5U);
  EXPECT_EQ(ticks[0].rfind("START ", 0), 0U) << ticks[0];
  EXPECT_EQ(ticks[0].substr(ticks[0].size() - 8), " 1000000");
  EXPECT_EQ(ticks[1], "R 0 1");
  EXPECT_EQ(ticks[2], "S 7 4");
  EXPECT_EQ(ticks[3], "T 7 1.2e-05 3.4e-05 2 4");
  EXPECT_EQ(ticks[4], "R 7 2");
  EXPECT_EQ(ticks.back(), "END 8 1") << "one Stopping status frame";
  const TickRecordParse timing_line = parse_tick_record(ticks[3]);
  ASSERT_TRUE(timing_line.record);
  EXPECT_EQ(timing_line.record->timing, timing);
  // config.toml: complete, with the outcome.
  const RecordingConfig config = read_config(directory / "config.toml");
  ASSERT_TRUE(config.outcome);
  EXPECT_TRUE(config.outcome->complete);
  EXPECT_EQ(config.outcome->stop_reason, "signal");
  EXPECT_EQ(config.outcome->frames_received, 3U);
  EXPECT_EQ(config.dbc.sha256.size(), 64U);

  // And the replay of exactly this: identical.
  const OutputComparison comparison = testing::check_recording(directory.path());
  EXPECT_TRUE(comparison.identical()) << comparison.differing << " differing, " << comparison.missing << " missing, "
                                      << comparison.extra << " extra";
  EXPECT_GT(comparison.compared, 3U);
}

// A BLF object's time is an offset from the file's start (the earliest time of its first container):
// a frame stamped before it, after that container was written (a clock stepped back), cannot be
// written. It is not lost silently: a write error, and the recording says it is incomplete.
TEST(Recorder, AFrameTheBlfLogCannotHoldIsAWriteErrorAndTheRecordingIsIncomplete) {
  ScratchDirectory directory("recorder-blf-before-start");
  RecorderOptions options;
  options.directory = directory.path();
  options.flush_interval = 1ms;
  RecordingConfig config = shipped_config();
  config.log_format = "blf";
  Recorder recorder(options, config);
  auto session = testing::make_session();
  const std::vector<can::TimedFrame> first{steering(10.0, 0, 1'700'000'000'000'400'000)};
  recorder.on_tick(0, first, session->tick(0, first), nullptr);
  // Wait until the writer has written the first container (the file grows past its 144-byte header):
  // the start is fixed then. A fixed sleep was too short on a loaded machine.
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  std::error_code error;
  while (!(std::filesystem::file_size(directory / "input.blf", error) > 144 && !error) &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_GT(std::filesystem::file_size(directory / "input.blf"), 144U) << "the first container was never written";
  const std::vector<can::TimedFrame> stepped_back{steering(11.0, 1, 1'699'999'999'000'000'000)};
  recorder.on_tick(1, stepped_back, session->tick(1, stepped_back), nullptr);
  recorder.on_finish(1, session->finish());
  const RecorderStatistics statistics = recorder.stop("signal");
  EXPECT_EQ(statistics.write_errors, 1U);
  const RecordingConfig written = read_config(directory / "config.toml");
  ASSERT_TRUE(written.outcome);
  EXPECT_FALSE(written.outcome->complete);
  EXPECT_EQ(written.outcome->write_errors, 1U);
}

TEST(Recorder, TheLoopThreadAllocatesNothingForTheRecording) {
  ScratchDirectory directory("recorder-allocation");
  RecorderOptions options;
  options.directory = directory.path();
  Recorder recorder(options, shipped_config());
  auto session = testing::make_session();
  std::vector<can::TimedFrame> received{steering(1.0, 0, 1)};
  std::optional<std::size_t> allocations;
  for (std::uint64_t tick = 0; tick < 400; ++tick) {
    received[0] = steering(1.0, tick, 1'700'000'000'000'000'000 + static_cast<std::int64_t>(tick) * 1'000'000);
    std::optional<test_support::AllocationCounter> counter;
    if (tick >= 10) counter.emplace();
    const auto sent = session->tick(tick, received);
    const TimingFigures timing{};
    recorder.on_tick(tick, received, sent, tick % 100 == 0 ? &timing : nullptr);
    if (counter) allocations = allocations.value_or(0) + counter->allocations();
  }
  recorder.on_finish(399, session->finish());
  recorder.stop("duration");
  ASSERT_TRUE(allocations);
  EXPECT_EQ(*allocations, 0U) << "Session::tick + Recorder::on_tick allocated on the loop thread";
}

TEST(Recorder, AFullRingDropsWholeTicksCountsThemAndTheRecordingSaysItIsIncomplete) {
  ScratchDirectory directory("recorder-full");
  RecorderOptions options;
  options.directory = directory.path();
  options.buffer_entries = 64;
  options.flush_interval = 10s;  // the writer sleeps through the burst: the ring must fill
  Recorder recorder(options, shipped_config());
  auto session = testing::make_session();
  std::vector<can::TimedFrame> received(4);
  for (std::uint64_t tick = 0; tick < 100; ++tick) {
    for (std::size_t index = 0; index < received.size(); ++index) {
      received[index] =
          steering(1.0, tick * 4 + index, 1'700'000'000'000'000'000 + static_cast<std::int64_t>(tick) * 1'000'000);
    }
    recorder.on_tick(tick, received, session->tick(tick, received), nullptr);
  }
  EXPECT_GT(recorder.dropped_ticks(), 80U) << "64 entries hold about a dozen ticks of 4 frames";
  recorder.on_finish(99, session->finish());
  const RecorderStatistics statistics = recorder.stop("duration");
  EXPECT_EQ(statistics.dropped_ticks, recorder.dropped_ticks());
  EXPECT_GE(statistics.dropped_frames, 4 * statistics.dropped_ticks);
  EXPECT_EQ(statistics.frames_received + 0U, 4 * (100 - statistics.dropped_ticks)) << "whole ticks, never parts of one";
  const RecordingConfig config = read_config(directory / "config.toml");
  ASSERT_TRUE(config.outcome);
  EXPECT_FALSE(config.outcome->complete);
  EXPECT_EQ(config.outcome->dropped_ticks, statistics.dropped_ticks);
  EXPECT_NE(testing::read_file(directory / "ticks.log").find("\nD "), std::string::npos) << "a D record in ticks.log";
  // A replay refuses it, naming the line; --lenient replays it anyway.
  try {
    testing::check_recording(directory.path());
    ADD_FAILURE() << "a recording with dropped ticks was replayed without complaint";
  } catch (const ReplayError& error) {
    EXPECT_NE(std::string(error.what()).find("ticks.log:"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("dropped"), std::string::npos) << error.what();
  }
  ReplayReadOptions lenient;
  lenient.lenient = true;
  EXPECT_FALSE(testing::check_recording(directory.path(), lenient).identical()) << "frames were lost: it cannot match";
}

// Lock-step has no deadline, so nothing may be lost: the same burst into the same small ring, but
// the loop waits for the writer (woken at once) instead of dropping; every tick is in the recording
// and it replays identically.
TEST(Recorder, InLockStepAFullRingMakesTheLoopWaitAndNoTickIsLost) {
  ScratchDirectory directory("recorder-wait");
  RecorderOptions options;
  options.directory = directory.path();
  options.buffer_entries = 64;
  options.flush_interval = 10s;  // the writer would sleep through the burst unless the loop wakes it
  options.wait_when_full = true;
  Recorder recorder(options, shipped_config());
  auto session = testing::make_session();
  std::vector<can::TimedFrame> received(4);
  for (std::uint64_t tick = 0; tick < 100; ++tick) {
    for (std::size_t index = 0; index < received.size(); ++index) {
      received[index] =
          steering(1.0, tick * 4 + index, 1'700'000'000'000'000'000 + static_cast<std::int64_t>(tick) * 1'000'000);
    }
    recorder.on_tick(tick, received, session->tick(tick, received), nullptr);
  }
  EXPECT_EQ(recorder.dropped_ticks(), 0U);
  recorder.on_finish(99, session->finish());
  const RecorderStatistics statistics = recorder.stop("duration");
  EXPECT_EQ(statistics.dropped_ticks, 0U);
  EXPECT_EQ(statistics.frames_received, 400U);
  const RecordingConfig config = read_config(directory / "config.toml");
  ASSERT_TRUE(config.outcome);
  EXPECT_TRUE(config.outcome->complete);
  EXPECT_TRUE(testing::check_recording(directory.path()).identical());
}

TEST(Recorder, RefusesADirectoryThatHoldsARecordingAlready) {
  ScratchDirectory directory("recorder-exists");
  testing::write_file(directory / "config.toml", "format = 1\n");
  RecorderOptions options;
  options.directory = directory.path();
  EXPECT_THROW(Recorder(options, shipped_config()), RecordingError);
  EXPECT_EQ(testing::read_file(directory / "config.toml"), "format = 1\n") << "the old recording was touched";
}

// A link named like a file of the recording, dangling or to a file outside, is never followed
// (issue 10.1): the recorder refuses and the target is neither created nor changed.
TEST(Recorder, RefusesALinkNamedLikeAnyOfItsFilesAndLeavesTheTargetUntouched) {
  for (const std::string name : {"config.toml", "config.toml.tmp", "input.log", "output.log", "ticks.log"}) {
    for (const bool dangling : {true, false}) {
      SCOPED_TRACE(name + (dangling ? " (dangling link)" : " (link to an existing file)"));
      ScratchDirectory scratch("recorder-link");
      const std::filesystem::path recording = scratch / "r";
      const std::filesystem::path target = scratch / "victim";
      std::filesystem::create_directory(recording);
      if (!dangling) testing::write_file(target, "precious\n");
      std::filesystem::create_symlink("../victim", recording / name);
      RecorderOptions options;
      options.directory = recording;
      try {
        Recorder recorder(options, shipped_config());
        recorder.stop("duration");
        ADD_FAILURE() << "the recorder followed the link";
      } catch (const RecordingError& error) {
        EXPECT_NE(std::string(error.what()).find(name), std::string::npos) << error.what();
      }
      if (dangling) {
        EXPECT_FALSE(std::filesystem::exists(target)) << "a file was created through the link";
      } else {
        EXPECT_EQ(testing::read_file(target), "precious\n") << "the file outside was overwritten";
      }
      EXPECT_TRUE(std::filesystem::is_symlink(recording / name)) << "the link itself is left as it was";
    }
  }
}

TEST(Recorder, RefusesADirectoryThatIsALink) {
  ScratchDirectory scratch("recorder-directory-link");
  std::filesystem::create_directory(scratch / "elsewhere");
  std::filesystem::create_directory_symlink("elsewhere", scratch / "r");
  RecorderOptions options;
  options.directory = scratch / "r";
  EXPECT_THROW(Recorder(options, shipped_config()), RecordingError);
  EXPECT_TRUE(std::filesystem::is_empty(scratch / "elsewhere")) << "a file was written through the link";
}

TEST(Recorder, ALiveLoopRecordedOnAnInProcessBusReplaysToIdenticalBytes) {
  ScratchDirectory directory("recorder-live");
  // 3 s of the shipped drive played in real time into the live loop (monotonic clock), with timing
  // figures every 100 ms: whatever the wall clock did (late ticks, overruns on a loaded machine),
  // the recording holds what the session consumed.
  const auto run =
      testing::record_in_process(directory.path(), testing::load_schedule(testing::shipped_drive_log(), 3s), 3000);
  EXPECT_EQ(run.live.loop.ticks_run, run.recorded.ticks);
  EXPECT_EQ(run.live.frames_received, run.recorded.frames_received);
  EXPECT_GT(run.recorded.frames_received, 800U);
  EXPECT_EQ(run.recorded.dropped_ticks, 0U);
  const std::string ticks = testing::read_file(directory / "ticks.log");
  EXPECT_NE(ticks.find("\nT "), std::string::npos) << "timing figures recorded";
  const OutputComparison comparison = testing::check_recording(directory.path());
  EXPECT_TRUE(comparison.identical()) << comparison.differing << " differing, " << comparison.missing << " missing, "
                                      << comparison.extra << " extra";
  EXPECT_GT(comparison.compared, 1500U) << "about 0.6 frames per tick";
  std::printf("in-process live run: %llu ticks, %llu overruns, %llu skipped; %llu frames compared\n",
              static_cast<unsigned long long>(run.live.loop.ticks_run),
              static_cast<unsigned long long>(run.live.timing.overruns),
              static_cast<unsigned long long>(run.live.timing.skipped_ticks),
              static_cast<unsigned long long>(comparison.compared));
}

}  // namespace
}  // namespace hilemu::hil
