// Several buses in one run (label unit, no kernel CAN): a vehicle bus and a private sensor bus, as a
// real EPS/ESC bench has. Each output goes out on its message's bus only, an input counts only on
// the bus the mapping reads it on (the same id on the other bus is another node's frame, not the
// driver's), and a recording of both buses replays to identical bytes on the same buses.

#include <optional>
#include <thread>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "tests/hilemu/core_support.hpp"
#include "tests/hilemu/replay_support.hpp"
#include "hil/replay/output_comparison.hpp"
#include "hil/replay/recorder.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/replay.hpp"
#include "hil/replay/replay_input.hpp"
#include "hil/session_setup.hpp"
#include "can/candump_log.hpp"
#include "can/frame_log_formats.hpp"

namespace hilemu::hil {
namespace {

using testing::input_frame;
using testing::ScratchDirectory;

constexpr can::Channel vehicle_bus = 0;
constexpr can::Channel sensor_bus = 1;

// The shipped mapping on two buses: wheel speeds and yaw/acceleration on the sensor bus, the rest
// (driver inputs, ECU requests, steering angle, status) on the vehicle bus.
void split_onto_two_buses(SignalMapping& mapping) {
  BusMapping vehicle;
  vehicle.name = "vehicle";
  vehicle.interface = "vcan0";
  BusMapping sensor;
  sensor.name = "sensor";
  sensor.interface = "vcan1";
  mapping.buses = {vehicle, sensor};
  for (OutputMapping& output : mapping.outputs) {
    output.bus = output.name == "WHEEL_SPEEDS" || output.name == "YAW_ACCEL" ? sensor_bus : vehicle_bus;
  }
}

SignalMapping two_bus_mapping() {
  SignalMapping mapping = testing::vehicle_mapping();
  split_onto_two_buses(mapping);
  return mapping;
}

can::TimedFrame on_bus(const Frame& frame, can::Channel channel, std::int64_t time_ns = 0) {
  can::TimedFrame timed;
  timed.frame = frame;
  timed.channel = channel;
  timed.time = std::chrono::nanoseconds(time_ns);
  return timed;
}

Frame steering(double angle, std::uint64_t counter) {
  return input_frame("DRIVER_STEERING", {{"SteeringWheelAngleCommand", angle}}, counter);
}

TEST(MultiBus, EachOutputGoesOutOnItsMessagesBusOnly) {
  const SignalMapping mapping = two_bus_mapping();
  auto session = testing::make_session(0.0, 0.001, nullptr, &mapping);
  const std::uint32_t wheel_speeds = mapping.find_output("WHEEL_SPEEDS")->message->id();
  const std::uint32_t yaw = mapping.find_output("YAW_ACCEL")->message->id();
  std::size_t on_sensor = 0;
  std::size_t on_vehicle = 0;
  for (std::uint64_t tick = 0; tick < 100; ++tick) {
    for (const can::TimedFrame& sent : session->tick(tick, {})) {
      const bool sensor_message = sent.frame.id == wheel_speeds || sent.frame.id == yaw;
      EXPECT_EQ(sent.channel, sensor_message ? sensor_bus : vehicle_bus) << "id 0x" << std::hex << sent.frame.id;
      EXPECT_EQ(sent.direction, can::Direction::transmit);
      ++(sent.channel == sensor_bus ? on_sensor : on_vehicle);
    }
  }
  EXPECT_GT(on_sensor, 0U);
  EXPECT_GT(on_vehicle, 0U);
}

TEST(MultiBus, AnInputIsAppliedOnlyFromTheBusTheMappingReadsItOn) {
  const SignalMapping mapping = two_bus_mapping();
  testing::NoticeCollector notices;
  auto session = testing::make_session(0.0, 0.001, &notices, &mapping);
  const std::vector<can::TimedFrame> wrong{on_bus(steering(90.0, 0), sensor_bus)};
  session->tick(0, wrong);
  EXPECT_EQ(session->inputs().statistics().wrong_bus, 1U);
  EXPECT_EQ(session->inputs().bus_statistics(sensor_bus).wrong_bus, 1U);
  EXPECT_EQ(session->inputs().statistics().applied, 0U) << "a steering frame on the sensor bus is not the driver's";
  EXPECT_EQ(notices.count(NoticeKind::wrong_bus), 1U);
  EXPECT_EQ(session->vehicle_inputs().steering_wheel_angle, 0.0);

  const std::vector<can::TimedFrame> right{on_bus(steering(90.0, 1), vehicle_bus)};
  session->tick(1, right);
  EXPECT_EQ(session->inputs().bus_statistics(vehicle_bus).applied, 1U);
  EXPECT_EQ(session->inputs().bus_statistics(sensor_bus).applied, 0U);
  EXPECT_NEAR(session->vehicle_inputs().steering_wheel_angle, 90.0 * M_PI / 180.0, 1e-9);
}

TEST(MultiBus, ARecordingOfTwoBusesNamesEachInterfaceAndReplaysIdentically) {
  ScratchDirectory directory("two-bus-recording");
  hil::Setup setup = load_setup({});
  split_onto_two_buses(*setup.mapping);
  const SignalMapping& mapping = *setup.mapping;
  RecorderOptions options;
  options.directory = directory.path();
  Recorder recorder(options, make_recording_config(setup, {"vcan0", "vcan1"}));
  auto session = setup.make_session();
  for (std::uint64_t tick = 0; tick < 300; ++tick) {
    std::vector<can::TimedFrame> received;
    if (tick % 10 == 0) {
      received.push_back(on_bus(steering(static_cast<double>(tick) / 10.0, tick / 10), vehicle_bus,
                                1'700'000'000'000'000'000 + static_cast<std::int64_t>(tick) * 1'000'000));
    }
    if (tick == 150) received.push_back(on_bus(steering(45.0, 3), sensor_bus, 1'700'000'000'150'000'000));
    recorder.on_tick(tick, received, session->tick(tick, received), nullptr);
  }
  recorder.on_finish(299, session->finish());
  recorder.stop("duration");

  const RecordingConfig config = read_config(directory / "config.toml");
  ASSERT_EQ(config.buses.size(), 2U);
  EXPECT_EQ(config.buses[1].name, "sensor");
  EXPECT_EQ(config.buses[1].interface, "vcan1");
  const std::string input_log = testing::read_file(directory / "input.log");
  EXPECT_NE(input_log.find(") vcan1 100#"), std::string::npos) << "the steering frame seen on the sensor bus";
  const std::string output_log = testing::read_file(directory / "output.log");
  const std::uint32_t wheel_speeds = mapping.find_output("WHEEL_SPEEDS")->message->id();
  EXPECT_NE(output_log.find(fmt::format(") vcan1 {:03X}#", wheel_speeds)), std::string::npos);
  EXPECT_EQ(output_log.find(fmt::format(") vcan0 {:03X}#", wheel_speeds)), std::string::npos)
      << "wheel speeds never go out on the vehicle bus";

  ReplayReadOptions read;
  const ReplayInput input = read_recording_input(directory.path(), config, read);
  auto replayed = setup.make_session();
  const ReplayRun run = run_replay(*replayed, input);
  SkippedLines skipped;
  const std::vector<OutputRecord> recorded = read_output_log(directory / "output.log", input.start, input.step_ns,
                                                             input.finish_frames, input.interfaces, false, skipped);
  const OutputComparison comparison = compare_outputs(recorded, run.outputs);
  EXPECT_TRUE(comparison.identical()) << comparison.differing << " differing, " << comparison.missing << " missing";
  EXPECT_GT(comparison.compared, 150U) << "300 ms of every output message";
  EXPECT_EQ(replayed->inputs().statistics().wrong_bus, 1U) << "the sensor-bus frame is refused in replay too";
}

// A frame log as candump -l text (any format the seam reads).
std::string as_candump(const std::filesystem::path& log) {
  const auto reader = can::open_frame_log_reader(log);
  std::string text;
  can::FrameLogRecord record;
  while (reader->next_frame(record))
    text += can::format_candump_log_line(record.entry, record.entry.channel_name) + "\n";
  return text;
}

// The lines without their "(stamp) ": two recordings of one run differ in their START only.
std::vector<std::string> without_stamps(const std::string& text) {
  std::vector<std::string> lines;
  for (std::size_t start = 0; start < text.size();) {
    const std::size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end - start);
    lines.push_back(line.substr(line.find(") ") + 2));
    start = end == std::string::npos ? text.size() : end + 1;
  }
  return lines;
}

// The loop drains one bus after the other: a sensor-bus frame received before a vehicle-bus one
// comes after it, within a tick and across ticks, so the input's times go back. The replay applies
// the frames in that order (ticks.log's R records count them), so a BLF recording keeps it: it holds
// exactly the candump recording's frames, times and order, and `hilemu replay DIR --check` of
// either is identical.
TEST(MultiBus, ABlfRecordingHoldsTheCandumpRecordingsFramesInTheirOrderAndReplaysIdentically) {
  ScratchDirectory directory("two-bus-blf-recording");
  SetupOptions setup_options;
  setup_options.mapping = testing::source_path("dbc/hilemu_vehicle_two_bus.mapping.toml");
  const hil::Setup setup = load_setup(setup_options);
  const can::Channel vehicle = *setup.mapping->find_bus("vehicle");
  const can::Channel sensor = *setup.mapping->find_bus("sensor");
  constexpr std::int64_t base = 1'700'000'000'000'000'000;
  const auto record = [&](const std::filesystem::path& into, const std::string& format) {
    RecorderOptions options;
    options.directory = into;
    options.flush_interval = std::chrono::milliseconds(1);  // several containers, the first one early
    RecordingConfig config = make_recording_config(setup, {"vcan0", "vcan1"});
    config.log_format = format;
    Recorder recorder(options, config);
    auto session = setup.make_session();
    for (std::uint64_t tick = 0; tick < 300; ++tick) {
      const std::int64_t now = base + static_cast<std::int64_t>(tick) * 1'000'000;
      std::vector<can::TimedFrame> received;
      if (tick % 10 == 0) {
        received.push_back(on_bus(steering(static_cast<double>(tick) / 10.0, tick / 10), vehicle, now + 800'000));
        received.push_back(on_bus(steering(1.0, tick), sensor, now + 200'000));  // earlier, drained later
      }
      if (tick % 10 == 1) received.push_back(on_bus(steering(2.0, tick), sensor, now - 500'000));  // before tick-1's
      recorder.on_tick(tick, received, session->tick(tick, received), nullptr);
      if (tick % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(3));  // let the writer flush
    }
    recorder.on_finish(299, session->finish());
    const RecorderStatistics statistics = recorder.stop("duration");
    EXPECT_EQ(statistics.write_errors, 0U) << format;
    EXPECT_EQ(statistics.frames_received, 90U) << format;
  };
  record(directory / "candump", "candump");
  record(directory / "blf", "blf");

  EXPECT_EQ(read_config(directory / "blf" / "config.toml").log_format, "blf");
  EXPECT_TRUE(std::filesystem::exists(directory / "blf" / "input.blf"));
  EXPECT_FALSE(std::filesystem::exists(directory / "blf" / "input.log"));
  EXPECT_EQ(testing::read_file(directory / "blf" / "input.blf").rfind("LOGG", 0), 0U);
  EXPECT_EQ(read_config(directory / "candump" / "config.toml").log_format, "candump");
  EXPECT_EQ(testing::read_file(directory / "candump" / "config.toml").find("log_format"), std::string::npos)
      << "a candump recording's config.toml is what it always was";
  const std::string input_log = testing::read_file(directory / "candump" / "input.log");
  ASSERT_NE(input_log.find("(1700000000.000800) vcan0 100#"), std::string::npos);
  ASSERT_LT(input_log.find("(1700000000.000800) vcan0"), input_log.find("(1700000000.000200) vcan1"))
      << "the times of input.log go back";
  EXPECT_EQ(as_candump(directory / "blf" / "input.blf"), input_log) << "the same frames, times and order";
  const std::string output_log = testing::read_file(directory / "candump" / "output.log");
  EXPECT_EQ(without_stamps(as_candump(directory / "blf" / "output.blf")), without_stamps(output_log));

  for (const std::string format : {"candump", "blf"}) {
    const std::filesystem::path out = directory / (format + "-replayed.log");
    const testing::CommandResult replay =
        testing::run_hilemu(fmt::format("replay '{}' --check --out '{}'", (directory / format).string(), out.string()));
    EXPECT_EQ(replay.status, 0) << format << ": " << replay.output;
    EXPECT_NE(replay.output.find("identical to the recording"), std::string::npos) << replay.output;
    EXPECT_EQ(without_stamps(testing::read_file(out)), without_stamps(output_log)) << format;
  }
}

TEST(MultiBus, ACheckAgainstARecordingComparesTheBusesToo) {
  // The same frame on another bus is a difference: a sensor frame that leaks onto the vehicle bus
  // would confuse a real ECU.
  OutputRecord recorded{5, steering(1.0, 0), sensor_bus, false, 1};
  OutputRecord replayed = recorded;
  replayed.channel = vehicle_bus;
  const OutputComparison comparison = compare_outputs({recorded}, {replayed});
  EXPECT_FALSE(comparison.identical());
  EXPECT_EQ(comparison.missing, 1U);
  EXPECT_EQ(comparison.extra, 1U);
}

TEST(MultiBus, TheStatusFrameOfTheTwoBusExampleCountsWhatEachBusCarried) {
  // Pages 3 and 4 of EMULATOR_STATUS (the two-bus example maps them): received, rejected and sent
  // frames per bus, so an ECU or a bench script sees a bus that went quiet or noisy.
  SetupOptions options;
  options.mapping = testing::source_path("dbc/hilemu_vehicle_two_bus.mapping.toml");
  const hil::Setup setup = load_setup(options);
  auto session = setup.make_session();
  const can::Channel vehicle = *setup.mapping->find_bus("vehicle");
  const can::Channel sensor = *setup.mapping->find_bus("sensor");
  std::uint64_t sent_on_sensor = 0;
  std::optional<Frame> vehicle_page;
  std::optional<Frame> sensor_page;
  for (std::uint64_t tick = 0; tick < 1000; ++tick) {
    std::vector<can::TimedFrame> received;
    if (tick % 10 == 0 && tick < 500) received.push_back(on_bus(steering(0.0, tick / 10), vehicle));
    if (tick == 100) received.push_back(on_bus(steering(0.0, 99), sensor));  // not the driver's bus: rejected
    for (const can::TimedFrame& frame : session->tick(tick, received)) {
      if (frame.channel == sensor) ++sent_on_sensor;
      if (frame.frame.id != 0x3F0) continue;
      const double page = testing::decoded(frame.frame, "EMULATOR_STATUS", "StatusPage");
      if (page == 3.0) vehicle_page = frame.frame;
      if (page == 4.0) sensor_page = frame.frame;
    }
  }
  ASSERT_TRUE(vehicle_page && sensor_page) << "pages 3 and 4 are sent in turn with the others";
  EXPECT_EQ(testing::decoded(*vehicle_page, "EMULATOR_STATUS", "Bus0FramesReceived"), 50.0);
  EXPECT_EQ(testing::decoded(*vehicle_page, "EMULATOR_STATUS", "Bus0FramesRejected"), 0.0);
  EXPECT_GT(testing::decoded(*vehicle_page, "EMULATOR_STATUS", "Bus0FramesSent"), 0.0);
  EXPECT_EQ(testing::decoded(*sensor_page, "EMULATOR_STATUS", "Bus1FramesReceived"), 1.0);
  EXPECT_EQ(testing::decoded(*sensor_page, "EMULATOR_STATUS", "Bus1FramesRejected"), 1.0);
  const double reported = testing::decoded(*sensor_page, "EMULATOR_STATUS", "Bus1FramesSent");
  EXPECT_GT(reported, 0.8 * static_cast<double>(sent_on_sensor)) << "the count lags by at most the status cycle";
  EXPECT_LE(reported, static_cast<double>(sent_on_sensor));
}

}  // namespace
}  // namespace hilemu::hil
