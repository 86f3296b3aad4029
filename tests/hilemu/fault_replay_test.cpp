// A faulted run recorded and replayed (docs/faults.md, docs/replay.md): the recording keeps the
// schedule (faults.toml, its SHA-256 in config.toml), `hilemu replay DIR` applies it by itself and
// --check finds zero differences; an edited schedule is refused, another one is a different run.

#include <algorithm>
#include <gtest/gtest.h>

#include <string>

#include <fmt/format.h>

#include "hil/replay/sha256.hpp"
#include "tests/hilemu/replay_support.hpp"

namespace hilemu::hil {
namespace {

using namespace std::chrono_literals;
using testing::ScratchDirectory;

// Every kind, each in its own window within the 1.2 s recorded.
constexpr const char* every_kind = R"(seed = 5
[[fault]]
kind = "offset"
signal = "YAW_ACCEL.YawRate"
start = 0.05
end = 0.15
value = 2.0
[[fault]]
kind = "stuck"
signal = "WHEEL_SPEEDS.WheelSpeedFL"
start = 0.1
duration = 0.1
value = 0
[[fault]]
kind = "stuck_last"
signal = "WHEEL_SPEEDS.WheelSpeedRR"
start = 0.1
duration = 0.1
[[fault]]
kind = "gain"
signal = "YAW_ACCEL.LateralAcceleration"
start = 0.2
duration = 0.1
factor = 1.5
[[fault]]
kind = "drift"
signal = "STEERING_ANGLE_SENSOR.SteeringWheelAngle"
start = 0.2
duration = 0.2
rate = 20
[[fault]]
kind = "noise"
signal = "YAW_ACCEL.LongitudinalAcceleration"
start = 0.3
duration = 0.2
standard_deviation = 0.5
[[fault]]
kind = "quantise"
signal = "VEHICLE_SPEED.VehicleSpeed"
start = 0.3
duration = 0.1
step = 2
[[fault]]
kind = "delay"
signal = "WHEEL_SPEEDS.WheelSpeedRL"
start = 0.4
duration = 0.1
ticks = 30
[[fault]]
kind = "drop"
message = "GROUND_TRUTH_POSITION"
start = 0.4
duration = 0.3
probability = 0.5
[[fault]]
kind = "drop"
message = "GROUND_TRUTH_ATTITUDE"
start = 0.5
duration = 0.1
every = 2
[[fault]]
kind = "delay"
message = "YAW_ACCEL"
start = 0.6
duration = 0.1
ticks = 15
[[fault]]
kind = "repeat"
message = "VEHICLE_SPEED"
start = 0.6
duration = 0.1
[[fault]]
kind = "freeze_counter"
message = "STEERING_ANGLE_SENSOR"
start = 0.7
duration = 0.1
[[fault]]
kind = "corrupt_crc"
message = "WHEEL_SPEEDS"
start = 0.7
duration = 0.1
[[fault]]
kind = "wrong_length"
message = "YAW_ACCEL"
start = 0.8
duration = 0.1
length = 5
[[fault]]
kind = "stop"
message = "STEERING_ANGLE_SENSOR"
start = 0.85
duration = 0.1
[[fault]]
kind = "error_frames"
rate = 200
start = 0.9
duration = 0.1
[[fault]]
kind = "flood"
rate = 1000
start = 1.0
duration = 0.1
[[fault]]
kind = "ignore_input"
message = "DRIVER_STEERING"
start = 0.9
duration = 0.25
)";

class FaultedRecording : public ::testing::Test {
 protected:
  void SetUp() override {
    schedule_ = scratch_ / "faults.toml";
    testing::write_file(schedule_, every_kind);
    SetupOptions options;
    options.faults = schedule_.string();
    recording_ = scratch_ / "recording";
    const auto run = testing::record_in_process(
        recording_, testing::load_schedule(testing::shipped_drive_log(), 1200ms), 1200, 100ms, options);
    ASSERT_EQ(run.recorded.dropped_ticks, 0U);
  }
  std::string dir() const { return fmt::format("'{}'", recording_.string()); }

  ScratchDirectory scratch_{"fault-replay"};
  std::filesystem::path schedule_;
  std::filesystem::path recording_;
};

TEST_F(FaultedRecording, KeepsTheScheduleAndReplaysItByteForByte) {
  EXPECT_EQ(testing::read_file(recording_ / "faults.toml"), every_kind);
  const std::string config = testing::read_file(recording_ / "config.toml");
  EXPECT_NE(config.find("[faults]"), std::string::npos) << config;
  EXPECT_NE(config.find("path = 'faults.toml'"), std::string::npos) << config;
  const std::string digest = sha256_hex(every_kind);
  EXPECT_NE(config.find(fmt::format("sha256 = '{}'", digest)), std::string::npos) << config;
  const std::string output = testing::read_file(recording_ / "output.log");
  EXPECT_NE(output.find(" 20000004#0000000000000000"), std::string::npos) << "error frames are recorded as such";
  EXPECT_NE(output.find(" 7FF#"), std::string::npos) << "the flood is recorded";

  const OutputComparison comparison = testing::check_recording(recording_);
  EXPECT_TRUE(comparison.identical()) << comparison.differing << " differing, " << comparison.missing << " missing, "
                                      << comparison.extra << " extra";
  // Every frame of the 1.2 s compared, error frames and flood included. The in-process run is live: a
  // loaded machine skips ticks (the overrun policy), so the count is the recording's own, about 820
  // on a quiet machine (791 seen under load), not a fixed number.
  const auto recorded_frames = static_cast<std::size_t>(std::count(output.begin(), output.end(), '\n'));
  EXPECT_EQ(comparison.compared, recorded_frames);
  EXPECT_GT(recorded_frames, 400U);
  // And the program, three times (nothing of one replay leaks into the next).
  for (int replay = 0; replay < 3; ++replay) {
    const auto result = testing::run_hilemu("replay " + dir() + " --check");
    EXPECT_EQ(result.status, 0) << result.output;
    EXPECT_NE(result.output.find("identical to the recording"), std::string::npos) << result.output;
    EXPECT_NE(result.output.find("faults: 19 faults, seed 5"), std::string::npos) << result.output;
    EXPECT_NE(result.output.find("fault-17: error_frames, on vehicle, from 0.9 s, to 1 s, 20 frames affected"),
              std::string::npos)
        << result.output;
  }
}

TEST_F(FaultedRecording, AnEditedScheduleIsRefusedAndAnotherOneIsADifferentRun) {
  testing::write_file(recording_ / "faults.toml", std::string(every_kind) + "# edited\n");
  const auto refused = testing::run_hilemu("replay " + dir() + " --check");
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_NE(refused.output.find("the fault schedule"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("has changed since the recording"), std::string::npos) << refused.output;
  testing::write_file(recording_ / "faults.toml", every_kind);
  const auto other = scratch_ / "other.toml";
  testing::write_file(other, "[[fault]]\nkind = \"stop\"\nmessage = \"YAW_ACCEL\"\n");
  const auto differs = testing::run_hilemu("replay " + dir() + " --check --faults '" + other.string() + "'");
  EXPECT_EQ(differs.status, 1) << differs.output;
  EXPECT_NE(differs.output.find("warning: replaying with fault schedule"), std::string::npos) << differs.output;
}

TEST_F(FaultedRecording, ABadScheduleStopsTheRunBeforeItStartsWithALocatedError) {
  const auto bad = scratch_ / "bad.toml";
  testing::write_file(bad, "[[fault]]\nkind = \"offset\"\nsignal = \"YAW_ACCEL.YawRat\"\nvalue = 1\n");
  const auto result = testing::run_hilemu("replay '" + testing::shipped_drive_log().string() +
                                          "' --duration 1 --out /dev/null --faults '" + bad.string() + "'");
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find(bad.string() + ":3:10: error: fault 'fault-1': no signal 'YawRat' in YAW_ACCEL (did "
                                              "you mean 'YawRate'?)"),
            std::string::npos)
      << result.output;
}

}  // namespace
}  // namespace hilemu::hil
