// Record and replay on a real kernel (label vcan; tools/test runs these inside tools/vcan-vm):
// `hilemu run --record` on a vcan interface driven by canplayer playing the shipped drive, then
// `hilemu replay DIR --check`, the recorded input.log played by canplayer, and a SIGTERM mid-run.
// Timing under qemu's TCG means nothing, and nothing here depends on it: whatever the loop did
// (late ticks, overruns, skipped ticks), the recording holds what the session consumed.

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "can/candump_format.hpp"
#include "tests/can_io/bus_harness.hpp"
#include "tests/can_io/vcan_support.hpp"
#include "tests/hilemu/core_support.hpp"
#include "tests/hilemu/replay_support.hpp"
#include "emulator/manoeuvres/scenarios.hpp"
#include "emulator/road_loader.hpp"
#include "hil/replay/recording.hpp"
#include "hil/session_setup.hpp"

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

// Issue 11's split-mu braking live over a kernel interface: `hilemu run --scenario split_mu_braking
// --road FILE --lock-step` (no ECU on the bus: one lock-step timeout, then the virtual clock runs
// free, so no tick is skipped however slow the VM is) ends with the manoeuvre, sends the same final
// heading and lateral position as the offline run on the same road (within the frames' resolution),
// pins the road in config.toml and replays to zero differences.
TEST(RecordOnVcan, SplitMuBrakingOnARoadFileRunsLiveAndReplaysWithZeroDifferences) {
  HILEMU_REQUIRE_LINK_ADMIN();
  ScratchInterface interface("hlm-road");
  ScratchDirectory directory("vcan-road");
  const fs::path road = directory / "split.toml";
  testing::write_file(road, "[[segment]]\nfrom_m = 0\nleft_friction = 0.9\nright_friction = 0.2\n");
  const fs::path recording = directory / "recording";
  ChildProcess emulator({HILEMU_EXECUTABLE, "run", "--iface", interface.name(), "--scenario", "split_mu_braking",
                         "--scenario-option", "speed=100", "--scenario-option", "abs=1", "--road", road.string(),
                         "--lock-step", "--lock-step-timeout", "2000", "--record", recording.string()});
  EXPECT_EQ(emulator.wait(), 0);

  const RecordingConfig config = read_config(recording / "config.toml");
  ASSERT_TRUE(config.outcome);
  EXPECT_TRUE(config.outcome->complete);
  ASSERT_TRUE(config.road);
  EXPECT_EQ(config.road->path, road.string());
  expect_replay_identical(recording);

  // The last heading and lateral position the emulator broadcast, against the offline run.
  double heading_deg = std::nan(""), position_y = std::nan("");
  const std::string output = testing::read_file(recording / "output.log");
  for (std::size_t start = 0; start < output.size();) {
    const std::size_t end = output.find('\n', start);
    const auto parsed = can::parse_candump_line(output.substr(start, end - start));
    start = end + 1;
    ASSERT_TRUE(parsed.record);
    const Frame& frame = parsed.record->frame;
    if (frame.id == 0x300) heading_deg = testing::decoded(frame, "GROUND_TRUTH_ATTITUDE", "Heading");
    if (frame.id == 0x301) position_y = testing::decoded(frame, "GROUND_TRUTH_POSITION", "PositionY");
  }
  namespace manoeuvres = emulator::manoeuvres;
  const hil::Setup setup = load_setup({});
  manoeuvres::RunSettings settings;
  settings.road = emulator::load_road(road).road;
  const manoeuvres::ScenarioResult offline = manoeuvres::run_scenario(
      *manoeuvres::find_scenario("split_mu_braking"), setup.parameters, settings, {{"speed", 100.0}, {"abs", 1.0}});
  double expected_heading = offline.recording.heading.back() * 180.0 / M_PI;
  if (expected_heading < 0.0) expected_heading += 360.0;  // the frame's 0 .. 360 deg
  EXPECT_NEAR(heading_deg, expected_heading, 0.011) << "deg (resolution 0.01)";
  EXPECT_NEAR(position_y, offline.recording.position_y.back(), 0.0011) << "m (resolution 0.001)";
  EXPECT_GT(expected_heading, 1.0) << "deg: the car turned towards the high-mu side (left)";
  std::printf("split mu live: heading %.2f deg (offline %.4f), y %.3f m (offline %.4f)\n", heading_deg,
              expected_heading, position_y, offline.recording.position_y.back());
}

// Two buses, as a bench wires them: the vehicle bus (driver, ECU requests, steering angle, status)
// and a private sensor bus (wheel speeds, yaw rate, accelerations), per the shipped two-bus mapping.
// candump on each bus sees only that bus's messages, and the recording of both replays identically.
TEST(RecordOnVcan, ATwoBusRunSendsEachMessageOnItsOwnBusAndReplaysWithZeroDifferences) {
  HILEMU_REQUIRE_LINK_ADMIN();
  ScratchInterface vehicle("hlm-veh");
  ScratchInterface sensor("hlm-sen");
  ScratchDirectory directory("vcan-two-bus");
  const fs::path mapping_file = fs::path(HILEMU_SOURCE_DIR) / "dbc" / "hilemu_vehicle_two_bus.mapping.toml";
  SetupOptions options;
  options.mapping = mapping_file.string();
  const hil::Setup setup = load_setup(options);
  ASSERT_EQ(setup.mapping->buses.size(), 2U);
  std::set<std::uint32_t> vehicle_ids;  // what may appear on the vehicle bus: its outputs, the inputs
  std::set<std::uint32_t> sensor_ids;
  for (const OutputMapping& output : setup.mapping->outputs) {
    (setup.mapping->buses[output.bus].name == "sensor" ? sensor_ids : vehicle_ids).insert(output.message->id());
  }
  for (const InputMapping& input : setup.mapping->inputs) vehicle_ids.insert(input.message->id());
  ASSERT_FALSE(sensor_ids.empty());

  const fs::path driver = drive_excerpt(directory.path(), 20.0, 24.0);
  const fs::path recording = directory / "recording";
  const fs::path vehicle_dump = directory / "vehicle.candump";
  const fs::path sensor_dump = directory / "sensor.candump";
  ChildProcess vehicle_listener(
      {"sh", "-c", fmt::format("exec candump -L {} > '{}'", vehicle.name(), vehicle_dump.string())});
  ChildProcess sensor_listener(
      {"sh", "-c", fmt::format("exec candump -L {} > '{}'", sensor.name(), sensor_dump.string())});
  ChildProcess emulator({HILEMU_EXECUTABLE, "run", "--mapping", mapping_file.string(), "--iface",
                         "vehicle=" + vehicle.name(), "--iface", "sensor=" + sensor.name(), "--speed", "45",
                         "--duration", "7", "--record", recording.string()});
  wait_for_broadcast(sensor.name());
  ASSERT_EQ(shell(fmt::format("canplayer -I '{}' {}=vcan0", driver.string(), vehicle.name())), 0);
  EXPECT_EQ(emulator.wait(), 0);
  std::this_thread::sleep_for(300ms);
  vehicle_listener.terminate();
  sensor_listener.terminate();
  vehicle_listener.wait();
  sensor_listener.wait();

  const auto ids_in = [](const fs::path& dump) {
    std::map<std::uint32_t, std::size_t> ids;
    const std::string text = testing::read_file(dump);
    std::size_t start = 0;
    while (start < text.size()) {
      const std::size_t end = text.find('\n', start);
      const auto parsed = can::parse_candump_line(text.substr(start, end - start));
      if (parsed) ++ids[parsed.record->frame.id];
      start = end == std::string::npos ? text.size() : end + 1;
    }
    return ids;
  };
  const auto on_vehicle = ids_in(vehicle_dump);
  const auto on_sensor = ids_in(sensor_dump);
  for (const auto& [id, count] : on_sensor) {
    EXPECT_TRUE(sensor_ids.count(id)) << fmt::format("0x{:X} ({} frames) on the sensor bus", id, count);
  }
  for (const std::uint32_t id : sensor_ids) {
    EXPECT_TRUE(on_sensor.count(id)) << fmt::format("sensor message 0x{:X} never reached the sensor bus", id);
  }
  for (const auto& [id, count] : on_vehicle) {
    EXPECT_TRUE(vehicle_ids.count(id)) << fmt::format("0x{:X} ({} frames) on the vehicle bus", id, count);
  }
  EXPECT_GT(on_vehicle.size(), 2U);

  const RecordingConfig config = read_config(recording / "config.toml");
  ASSERT_EQ(config.buses.size(), 2U);
  EXPECT_EQ(config.buses[0].interface, vehicle.name());
  EXPECT_EQ(config.buses[1].interface, sensor.name());
  ASSERT_TRUE(config.outcome);
  EXPECT_EQ(config.outcome->frames_received, line_count(driver)) << "every frame canplayer sent was recorded";
  expect_replay_identical(recording);
}

}  // namespace
}  // namespace hilemu::hil
