// Record and replay on a real kernel (label vcan; tools/test runs these inside tools/vcan-vm):
// `hilemu run --record` on a vcan interface driven by canplayer playing the shipped drive, then
// `hilemu replay DIR --check`, the recorded input.log played by canplayer, and a SIGTERM mid-run.
// Timing under qemu's TCG means nothing, and nothing here depends on it: whatever the loop did
// (late ticks, overruns, skipped ticks), the recording holds what the session consumed.

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "can/candump_format.hpp"
#include "tests/can_io/bus_harness.hpp"
#include "tests/can_io/vcan_support.hpp"
#include "tests/hilemu/replay_support.hpp"
#include "hil/replay/recording.hpp"

namespace hilemu::hil {
namespace {

using namespace std::chrono_literals;
using can_io::testing::ChildProcess;
using can_io::testing::ScratchInterface;
using can_io::testing::shell;
using testing::ScratchDirectory;
namespace fs = std::filesystem;

// The lines of the shipped drive from `from` to `to` seconds (canplayer keeps their spacing).
fs::path drive_excerpt(const fs::path& directory, double from, double to) {
  const std::string text = testing::read_file(testing::shipped_drive_log());
  std::string excerpt;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    const double stamp = std::stod(line.substr(1, line.find(')') - 1)) - 1700000000.0;
    if (stamp >= from && stamp < to) excerpt += line + "\n";
  }
  const fs::path path = directory / "driver.log";
  testing::write_file(path, excerpt);
  return path;
}

std::size_t line_count(const fs::path& file) {
  const std::string text = testing::read_file(file);
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

void wait_for_broadcast(const std::string& interface) {
  ASSERT_EQ(shell(fmt::format("timeout 60 candump -n 1 {} >/dev/null", interface)), 0) << "hilemu run did not start";
}

void expect_replay_identical(const fs::path& recording) {
  const auto result = testing::run_hilemu("replay '" + recording.string() + "' --check");
  EXPECT_EQ(result.status, 0) << result.output;
  EXPECT_NE(result.output.find(" 0 differing, 0 missing, 0 extra: identical to the recording"), std::string::npos)
      << result.output;
  std::printf("%s", result.output.c_str());
}

TEST(RecordOnVcan, ALiveRunDrivenByCanplayerReplaysWithZeroDifferences) {
  HILEMU_REQUIRE_LINK_ADMIN();
  ScratchInterface interface("hlm-rec");
  ScratchDirectory directory("vcan-record");
  const fs::path driver = drive_excerpt(directory.path(), 20.0, 26.0);  // lane change, corner, ESC braking
  const fs::path recording = directory / "recording";
  ChildProcess emulator({HILEMU_EXECUTABLE, "run", "--iface", interface.name(), "--speed", "45", "--duration", "9",
                         "--record", recording.string()});
  wait_for_broadcast(interface.name());
  ASSERT_EQ(shell(fmt::format("canplayer -I '{}' {}=vcan0", driver.string(), interface.name())), 0);
  EXPECT_EQ(emulator.wait(), 0);

  const RecordingConfig config = read_config(recording / "config.toml");
  ASSERT_TRUE(config.outcome);
  EXPECT_TRUE(config.outcome->complete);
  EXPECT_EQ(config.outcome->frames_received, line_count(driver)) << "every frame canplayer sent was recorded";
  EXPECT_EQ(line_count(recording / "input.log"), line_count(driver));
  expect_replay_identical(recording);
}

TEST(RecordOnVcan, CanplayerPlaysTheRecordedInputLogUnchanged) {
  HILEMU_REQUIRE_LINK_ADMIN();
  ScratchInterface interface("hlm-play");
  ScratchDirectory directory("vcan-play");
  const fs::path driver = drive_excerpt(directory.path(), 40.0, 42.0);
  const fs::path recording = directory / "recording";
  {
    ChildProcess emulator(
        {HILEMU_EXECUTABLE, "run", "--iface", interface.name(), "--duration", "5", "--record", recording.string()});
    wait_for_broadcast(interface.name());
    ASSERT_EQ(shell(fmt::format("canplayer -I '{}' {}=vcan0", driver.string(), interface.name())), 0);
    ASSERT_EQ(emulator.wait(), 0);
  }
  // The recording's input.log into canplayer (its own interface name, as recorded), candump listening.
  const std::size_t expected = line_count(recording / "input.log");
  ASSERT_GT(expected, 100U);
  ChildProcess candump({"candump", "-L", "-n", std::to_string(expected), interface.name()});
  std::this_thread::sleep_for(300ms);
  ASSERT_EQ(shell(fmt::format("canplayer -I '{}'", (recording / "input.log").string())), 0)
      << "canplayer refused the recorded input.log";
  const std::string recorded = testing::read_file(recording / "input.log");
  std::size_t start = 0;
  for (std::size_t index = 0; index < expected; ++index) {
    const auto heard = candump.read_line(60s);
    ASSERT_TRUE(heard) << "candump heard " << index << " of " << expected << " frames";
    const std::size_t end = recorded.find('\n', start);
    const auto played = can::parse_candump_line(*heard);
    const auto original = can::parse_candump_line(recorded.substr(start, end - start));
    start = end + 1;
    ASSERT_TRUE(played && original) << *heard;
    ASSERT_EQ(played.record->frame, original.record->frame) << "frame " << index;
  }
}

TEST(RecordOnVcan, ASigtermMidRunLeavesACompleteReplayableRecording) {
  HILEMU_REQUIRE_LINK_ADMIN();
  ScratchInterface interface("hlm-term");
  ScratchDirectory directory("vcan-term");
  const fs::path driver = drive_excerpt(directory.path(), 2.0, 30.0);
  const fs::path recording = directory / "recording";
  ChildProcess emulator({HILEMU_EXECUTABLE, "run", "--iface", interface.name(), "--record", recording.string()});
  wait_for_broadcast(interface.name());
  ChildProcess player({"canplayer", "-I", driver.string(), interface.name() + "=vcan0"});
  std::this_thread::sleep_for(3s);
  emulator.terminate();  // SIGTERM while the driver is still sending
  EXPECT_EQ(emulator.wait(), 0);
  player.terminate();
  player.wait();

  const RecordingConfig config = read_config(recording / "config.toml");
  ASSERT_TRUE(config.outcome);
  EXPECT_TRUE(config.outcome->complete);
  EXPECT_EQ(config.outcome->stop_reason, "signal");
  EXPECT_GT(config.outcome->frames_received, 50U);
  const std::string ticks = testing::read_file(recording / "ticks.log");
  EXPECT_NE(ticks.rfind("\nEND "), std::string::npos) << "ticks.log has its END record";
  expect_replay_identical(recording);
}

}  // namespace
}  // namespace hilemu::hil
