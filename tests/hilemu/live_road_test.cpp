// `hilemu run --road` (SessionOptions::road, docs/road.md "Live"): with a scenario the road goes to
// the manoeuvre's built-in driver, the code `hilemu scenario --road` runs offline, so split-mu braking
// live follows the offline trajectory to the bit and reports the same heading change and lateral
// deviation; without a scenario the session looks the road up under the wheels itself; the road file
// and its SHA-256 are in the recording's config.toml, so replay re-creates the same road and refuses
// a changed one.

#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "emulator/manoeuvres/scenario_support.hpp"
#include "emulator/manoeuvres/scenarios.hpp"
#include "emulator/road_loader.hpp"
#include "hil/live/live_runner.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/sha256.hpp"
#include "tests/hilemu/core_support.hpp"
#include "tests/hilemu/replay_support.hpp"
#include "tests/hilemu/scenario_pause.hpp"
#include "tests/hilemu/silent_bus.hpp"
#include "tests/support/allocation_counter.hpp"

namespace hilemu::hil {
namespace {

using namespace testing;
namespace fs = std::filesystem;

// Issue 11's split-mu: 0.9 (dry asphalt) under the left wheels, 0.2 (ice) under the right.
constexpr const char* split_mu_road =
    "description = \"split mu 0.9 left / 0.2 right\"\n"
    "[[segment]]\n"
    "from_m = 0\n"
    "left_friction = 0.9\n"
    "right_friction = 0.2\n";

// Dry up to 60 m, ice beyond (the shipped mu_jump's numbers).
constexpr const char* mu_jump_road =
    "[[segment]]\n"
    "from_m = 0\n"
    "friction = 0.9\n"
    "[[segment]]\n"
    "from_m = 60\n"
    "friction = 0.2\n";
constexpr double jump_distance = 60.0;  // m

SetupOptions split_mu_braking(const std::filesystem::path& road, double abs) {
  SetupOptions options;
  options.scenario = "split_mu_braking";
  options.scenario_options = {{"speed", 100.0}, {"abs", abs}};
  options.road = road.string();
  return options;
}

double metric(const emulator::manoeuvres::Summary& summary, const std::string& name) {
  for (const auto& metric : summary.metrics) {
    if (metric.name == name) return metric.value;
  }
  ADD_FAILURE() << "no metric " << name;
  return std::nan("");
}

// `hilemu scenario split_mu_braking --speed 100 --abs N --road FILE` through the library (the verb's
// run_scenario with RunSettings::road), and the same set-up live: sample k offline is the state after
// k model steps, the session's after tick k - 1.
void expect_live_equals_offline(double abs) {
  ScratchDirectory directory("live-road-split");
  write_file(directory / "split.toml", split_mu_road);
  const hil::Setup setup = load_setup(split_mu_braking(directory / "split.toml", abs));
  ASSERT_TRUE(setup.session_options.scenario);
  ASSERT_TRUE(setup.session_options.road);

  namespace manoeuvres = emulator::manoeuvres;
  const manoeuvres::ScenarioDefinition* definition = manoeuvres::find_scenario("split_mu_braking");
  ASSERT_NE(definition, nullptr);
  manoeuvres::RunSettings settings;
  settings.step_size = setup.options.step;
  settings.speed_controller = setup.session_options.scenario->settings.speed_controller;
  settings.road = emulator::load_road(directory / "split.toml").road;
  const manoeuvres::ScenarioResult offline =
      manoeuvres::run_scenario(*definition, setup.parameters, settings, {{"speed", 100.0}, {"abs", abs}});
  const manoeuvres::Recording& recording = offline.recording;
  ASSERT_GT(recording.size(), 1000U);
  ASSERT_EQ(recording.step_size, setup.options.step) << "the offline run kept every step";

  auto session = setup.make_session();
  std::vector<double> heading{recording.heading[0]}, lateral{recording.position_y[0]};
  std::uint64_t tick = 0;
  for (; tick + 1 < recording.size(); ++tick) {
    ASSERT_FALSE(session->manoeuvre_finished()) << "the session ended before the manoeuvre, tick " << tick;
    session->tick(tick, {});
    const std::size_t sample = tick + 1;
    const emulator::VehicleOutputs& live = session->vehicle_outputs();
    // Exact equality: the same code on the same road, nothing may differ in the last bit.
    ASSERT_EQ(live.heading, recording.heading[sample]) << "abs " << abs << " sample " << sample;
    ASSERT_EQ(live.position_y, recording.position_y[sample]) << "abs " << abs << " sample " << sample;
    ASSERT_EQ(live.position_x, recording.position_x[sample]) << "abs " << abs << " sample " << sample;
    ASSERT_EQ(live.yaw_rate, recording.yaw_rate[sample]) << "abs " << abs << " sample " << sample;
    ASSERT_EQ(live.slip_ratio[0], recording.slip_ratio[0][sample]) << "abs " << abs << " sample " << sample;
    ASSERT_EQ(live.slip_ratio[1], recording.slip_ratio[1][sample]) << "abs " << abs << " sample " << sample;
    heading.push_back(live.heading);
    lateral.push_back(live.position_y);
  }
  ASSERT_EQ(heading.size(), recording.size()) << "every step of the manoeuvre compared";
  // Then the pause after the run (its last commands held while it is analysed), and the end.
  testing::expect_pause_then_end(*session, tick, setup.options, abs ? "with abs" : "without abs");

  // The reported figures, from the live trajectory at the offline run's brake application and stop.
  std::size_t start = 0;
  for (const auto& phase : recording.phases) {
    if (phase.name == "braking") start = phase.first;
  }
  ASSERT_GT(start, 0U);
  std::size_t stop = recording.size() - 1;
  for (std::size_t i = start; i < recording.size(); ++i) {
    if (std::hypot(recording.speed[i], recording.lateral_velocity[i]) <= 0.05) {
      stop = i;
      break;
    }
  }
  // Converted exactly as the analysis converts it (x / (pi/180)); x * 180 / pi may round differently.
  const double heading_change = emulator::manoeuvres::support::to_degrees(heading[stop] - heading[start]);
  const double deviation = lateral[stop] - lateral[start];
  EXPECT_EQ(heading_change, metric(offline.summary, "heading_change_at_stop")) << "abs " << abs;
  EXPECT_EQ(deviation, metric(offline.summary, "lateral_deviation_at_stop")) << "abs " << abs;
  // Physics: more brake force on the left (high mu) turns the car to the left (positive, ISO 8855).
  EXPECT_GT(heading_change, 1.0) << "deg, abs " << abs;
}

TEST(LiveRoad, SplitMuBrakingAt100WithoutAbsEqualsTheOfflineRunOnTheSameRoadToTheBit) {
  expect_live_equals_offline(0.0);
}

TEST(LiveRoad, SplitMuBrakingAt100WithTheIdealAbsEqualsTheOfflineRunOnTheSameRoadToTheBit) {
  expect_live_equals_offline(1.0);
}

TEST(LiveRoad, TheRoadReplacesTheScenariosOwn) {
  // The scenario's own road is 0.2 left / 0.9 right (its defaults): on the file's mirror image the
  // car must turn the other way, which it can only if the file's road reached the driver.
  ScratchDirectory directory("live-road-own");
  write_file(directory / "split.toml", split_mu_road);
  const auto final_heading = [](const SetupOptions& options) {
    const hil::Setup setup = load_setup(options);
    auto session = setup.make_session();
    for (std::uint64_t tick = 0; !session->manoeuvre_finished(); ++tick) session->tick(tick, {});
    return session->vehicle_outputs().heading;
  };
  SetupOptions own = split_mu_braking(directory / "split.toml", 0.0);
  own.road.clear();
  EXPECT_LT(final_heading(own), -0.02) << "rad: more braking on the right (scenario default) turns right";
  EXPECT_GT(final_heading(split_mu_braking(directory / "split.toml", 0.0)), 0.02) << "rad: the file turns left";
}

// A driver over CAN brakes at a constant master-cylinder pressure from 100 km/h on a mu jump: the
// session (no scenario) looks the road up itself, so the front wheels lock once they reach the ice at
// 60 m, not before, while on a uniform dry road (--friction 0.9) they keep rolling.
struct BrakingTrace {
  std::vector<double> distance;               // m, position x of the CG (straight ahead)
  std::vector<double> front_slip;             // the front-left wheel's slip ratio (-1: locked)
  std::vector<double> wheel_speed_frame_kmh;  // WheelSpeedFL of each WHEEL_SPEEDS frame sent
};

BrakingTrace brake_on(const std::string& road, std::optional<double> friction = std::nullopt) {
  SetupOptions options;
  options.speed_kmh = 100.0;
  options.road = road;
  options.friction = friction;
  const hil::Setup setup = load_setup(options);
  auto session = setup.make_session();
  BrakingTrace trace;
  std::uint64_t counter = 0;
  for (std::uint64_t tick = 0; tick < 8000; ++tick) {
    std::vector<can::TimedFrame> received;
    if (tick % 10 == 0) {
      received.push_back({input_frame("DRIVER_PEDALS", {{"MasterCylinderPressure", 30.0}}, counter++), {}});
    }
    const std::vector<Frame> sent = frames_of(session->tick(tick, received));
    const emulator::VehicleOutputs& outputs = session->vehicle_outputs();
    if (outputs.vehicle_speed < 3.0) break;
    trace.distance.push_back(outputs.position_x);
    trace.front_slip.push_back(outputs.slip_ratio[0]);
    for (const Frame& frame : frames_with_id(sent, 512)) {
      trace.wheel_speed_frame_kmh.push_back(decoded(frame, "WHEEL_SPEEDS", "WheelSpeedFL"));
    }
  }
  return trace;
}

TEST(LiveRoad, WithoutAScenarioTheSessionLooksTheRoadUpUnderTheWheels) {
  ScratchDirectory directory("live-road-jump");
  write_file(directory / "jump.toml", mu_jump_road);
  const BrakingTrace jump = brake_on((directory / "jump.toml").string());
  const BrakingTrace uniform = brake_on("", 0.9);
  const hil::Setup setup = load_setup({});
  const double front_axle = setup.parameters.chassis.cg_to_front_axle;  // m ahead of the CG

  // The first step with the front wheel sliding (slip below -0.2): the front axle is then just past
  // the jump, 60 m - l_f of CG travel; on the uniform road it never slides. Until the front axle
  // reaches the ice both roads are the same 0.9: the same wheel speeds to the bit.
  std::size_t first_slide = jump.front_slip.size();
  for (std::size_t i = 0; i < jump.front_slip.size(); ++i) {
    if (jump.front_slip[i] < -0.2) {
      first_slide = i;
      break;
    }
  }
  ASSERT_LT(first_slide, jump.front_slip.size())
      << "the front wheel never slid on the ice; at the end: " << jump.distance.back() << " m, slip "
      << jump.front_slip.back();
  EXPECT_GT(jump.distance[first_slide], jump_distance - front_axle) << "m: not before the ice";
  EXPECT_LT(jump.distance[first_slide], jump_distance - front_axle + 2.0) << "m: at once on the ice";
  ASSERT_GE(uniform.distance.size(), first_slide);
  for (std::size_t i = 0; jump.distance[i] < jump_distance - front_axle - 0.5; ++i) {
    ASSERT_EQ(jump.front_slip[i], uniform.front_slip[i]) << "step " << i << ": the same dry road before the jump";
  }
  for (double slip : uniform.front_slip) ASSERT_GT(slip, -0.2) << "the uniform road's wheel rolls";
  // What the ECU reads: the wheel-speed frames show the locked wheel as well.
  ASSERT_FALSE(jump.wheel_speed_frame_kmh.empty());
  double lowest = 1e9;
  for (double speed : jump.wheel_speed_frame_kmh) lowest = std::min(lowest, speed);
  EXPECT_LT(lowest, 20.0) << "km/h: a front wheel locked on the ice, seen on the bus";
}

TEST(LiveRoad, TheRoadTrackingTickAllocatesNothing) {
  const hil::Setup setup = load_setup([] {
    SetupOptions options;
    options.speed_kmh = 100.0;
    options.road = "checkerboard";
    return options;
  }());
  auto session = setup.make_session();
  for (std::uint64_t tick = 0; tick < 100; ++tick) session->tick(tick, {});
  test_support::AllocationCounter counter;
  for (std::uint64_t tick = 100; tick < 3000; ++tick) session->tick(tick, {});
  EXPECT_EQ(counter.allocations(), 0U);
}

TEST(LiveRoad, FrictionAndARoadAreRefusedTogether) {
  SetupOptions options;
  options.road = "split_mu";
  options.friction = 0.5;
  try {
    load_setup(options);
    FAIL() << "--friction with --road was accepted";
  } catch (const SetupError& error) {
    EXPECT_NE(std::string(error.what()).find("--friction and --road"), std::string::npos) << error.what();
  }
}

TEST(LiveRoad, AMappingThatFeedsTheRoadFromTheBusIsRefusedWithARoadFile) {
  ScratchDirectory directory("live-road-mapping");
  std::string mapping = read_file(source_path("dbc/hilemu_vehicle.mapping.toml"));
  // BrakePedalPosition is unused by the shipped mapping: feed road.friction_coefficient from it.
  const std::string anchor =
      "signals.MasterCylinderPressure = { input = \"master_cylinder_pressure\", fail_safe = 0 }\n";
  ASSERT_NE(mapping.find(anchor), std::string::npos);
  mapping.replace(mapping.find(anchor), anchor.size(),
                  anchor + "signals.BrakePedalPosition = { input = \"road.friction_coefficient\", fail_safe = 1 }\n");
  write_file(directory / "road_from_bus.mapping.toml", mapping);
  SetupOptions options;
  options.mapping = (directory / "road_from_bus.mapping.toml").string();
  ASSERT_NO_THROW(load_setup(options)) << "the mapping itself is valid";
  options.road = "split_mu";
  try {
    load_setup(options);
    FAIL() << "a bus-fed road with --road was accepted";
  } catch (const SetupError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("road_from_bus.mapping.toml:"), std::string::npos) << message;
    EXPECT_NE(message.find("road.friction_coefficient"), std::string::npos) << message;
    EXPECT_NE(message.find("DRIVER_PEDALS"), std::string::npos) << message;
  }
}

TEST(LiveRoad, ABadRoadFileOnRunIsALocatedErrorWithExitStatus2) {
  ScratchDirectory directory("live-road-bad");
  write_file(directory / "bad.toml", "[[segment]]\nfrom_m = 0\nfriction = 2.5\n");
  for (const std::string check : {" --check", ""}) {
    const CommandResult result = run_hilemu("run --iface vcan0 --scenario split_mu_braking --road '" +
                                            (directory / "bad.toml").string() + "'" + check);
    EXPECT_EQ(result.status, 2) << result.output;
    EXPECT_NE(result.output.find((directory / "bad.toml").string() + ":3:12: error: segment[1].friction: 2.5 is "
                                                                     "outside [0, 2]"),
              std::string::npos)
        << result.output;
  }
}

TEST(LiveRoad, ARecordedRunOnARoadReplaysToZeroDifferencesAndAChangedRoadIsRefused) {
  ScratchDirectory directory("live-road-record");
  write_file(directory / "split.toml", split_mu_road);
  const hil::Setup setup = load_setup(split_mu_braking(directory / "split.toml", 1.0));
  auto session = setup.make_session();
  RecorderOptions record;
  record.directory = directory / "run";
  record.step = session->step();
  Recorder recorder(record, make_recording_config(setup, {"vcan0"}));
  LiveOptions live;
  live.lock_step_timeout = std::chrono::milliseconds(20);  // no ECU: one timeout, then as fast as it goes
  LiveRunner runner(*session, live, nullptr, &recorder);
  SilentBus bus;
  const LiveResult result = runner.run(bus);
  const RecorderStatistics recorded = recorder.stop("manoeuvre");
  EXPECT_EQ(result.loop.reason, realtime::StopReason::callback_returned_false) << "ended by the manoeuvre";
  EXPECT_GT(recorded.ticks, 1000U);

  const std::string config = read_file(directory / "run" / std::string(recording_config_file));
  EXPECT_NE(config.find("[road]"), std::string::npos) << config;
  EXPECT_NE(config.find(sha256_hex(split_mu_road)), std::string::npos) << config;
  const RecordingConfig read = read_config(directory / "run" / std::string(recording_config_file));
  ASSERT_TRUE(read.road);
  EXPECT_EQ(read.road->path, (directory / "split.toml").string());

  const OutputComparison comparison = check_recording(directory / "run");
  EXPECT_TRUE(comparison.identical()) << comparison.differing << " differing, " << comparison.missing << " missing";
  EXPECT_GT(comparison.compared, 1000U);
  const std::string run = "'" + (directory / "run").string() + "'";
  const CommandResult replay = run_hilemu("replay " + run + " --check");
  EXPECT_EQ(replay.status, 0) << replay.output;

  // The road file edited after the recording: refused, naming it and both digests.
  write_file(directory / "split.toml", std::string(split_mu_road) + "[[segment]]\nfrom_m = 30\nfriction = 0.9\n");
  const CommandResult changed = run_hilemu("replay " + run + " --check");
  EXPECT_EQ(changed.status, 2) << changed.output;
  EXPECT_NE(changed.output.find("the road " + (directory / "split.toml").string() + " has changed since the recording"),
            std::string::npos)
      << changed.output;
  // Given on purpose (--road FILE): replayed with a warning, and the different road shows.
  const CommandResult anyway =
      run_hilemu("replay " + run + " --check --road '" + (directory / "split.toml").string() + "'");
  EXPECT_EQ(anyway.status, 1) << anyway.output;
  EXPECT_NE(anyway.output.find("warning: replaying with road"), std::string::npos) << anyway.output;
}

TEST(LiveRoad, AShippedRoadWhosePathIsGoneIsFoundAgainByNameAndAPathForANameIsRefused) {
  // A recording moved to another machine: the shipped road is found by its name in the data
  // directories (as a preset is); a name that is a path is never opened as one.
  ScratchDirectory directory("live-road-name");
  SetupOptions options;
  options.road = "checkerboard";
  options.speed_kmh = 60.0;
  record_in_process(directory / "run", load_schedule(shipped_drive_log(), std::chrono::seconds(2)), 2000,
                    std::chrono::milliseconds(100), options);
  const fs::path config_file = directory / "run" / std::string(recording_config_file);
  const std::string config = read_file(config_file);
  const RecordingConfig read = read_config(config_file);
  ASSERT_TRUE(read.road);
  EXPECT_EQ(read.road->name, "checkerboard");
  // The recorded road path moved away (std::regex is avoided: GCC 12's -O2 -Werror trips over it).
  std::string moved = config;
  const std::size_t path = moved.find("path = '", moved.find("[road]"));
  ASSERT_NE(path, std::string::npos) << config;
  const std::size_t end = moved.find('\'', path + 8);
  ASSERT_NE(moved.substr(path, end - path).find("checkerboard.toml"), std::string::npos) << config;
  moved.replace(path, end + 1 - path, "path = '/nonexistent/roads/checkerboard.toml'");
  ASSERT_NE(moved, config);
  write_file(config_file, moved);
  const std::string run = "'" + (directory / "run").string() + "'";
  const CommandResult by_name = run_hilemu("replay " + run + " --check");
  EXPECT_EQ(by_name.status, 0) << by_name.output;

  std::string renamed = moved;
  const std::size_t name = renamed.find("name = 'checkerboard'");
  ASSERT_NE(name, std::string::npos) << moved;
  renamed.replace(name, std::string("name = 'checkerboard'").size(), "name = '../etc/passwd'");
  write_file(config_file, renamed);
  const CommandResult refused = run_hilemu("replay " + run + " --check");
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_NE(refused.output.find("road.name '../etc/passwd' is not a road name"), std::string::npos) << refused.output;
}

}  // namespace
}  // namespace hilemu::hil
