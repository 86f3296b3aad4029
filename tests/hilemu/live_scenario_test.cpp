// `hilemu run --scenario` (SessionOptions::scenario): the manoeuvre's built-in driver inside the
// session is the code `hilemu scenario` runs offline (emulator/manoeuvres/manoeuvre_driver.hpp), so
// with no ECU on the bus the live vehicle follows the offline trajectory to the bit; the scenario and
// its options are in the recording's config.toml, so replay re-creates the same driver and
// reproduces the run byte for byte.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "emulator/manoeuvres/runner.hpp"
#include "emulator/manoeuvres/scenarios.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/hilemu/core_support.hpp"
#include "tests/hilemu/replay_support.hpp"
#include "tests/hilemu/scenario_pause.hpp"
#include "tests/hilemu/silent_bus.hpp"
#include "hil/control/command.hpp"
#include "hil/live/live_runner.hpp"
#include "hil/replay/recording.hpp"

namespace hilemu::hil {
namespace {

using namespace testing;

SetupOptions scenario_setup(const std::string& name, std::map<std::string, double, std::less<>> options = {}) {
  SetupOptions setup;
  setup.scenario = name;
  setup.scenario_options = std::move(options);
  return setup;
}

// Offline (run_manoeuvre) and the session with no frames, sample by sample: sample k is the state
// after k model steps, the session's state after tick k - 1.
void expect_same_trajectory(const std::string& name, std::map<std::string, double, std::less<>> options = {}) {
  const hil::Setup setup = load_setup(scenario_setup(name, std::move(options)));
  ASSERT_TRUE(setup.session_options.scenario);
  const ScenarioDrive& drive = *setup.session_options.scenario;
  emulator::manoeuvres::RunSettings settings;
  settings.step_size = setup.options.step;
  settings.model = setup.model;
  settings.speed_controller = drive.settings.speed_controller;
  settings.max_recorded_samples = 10'000'000;
  const emulator::manoeuvres::Recording offline =
      emulator::manoeuvres::run_manoeuvre(drive.first_run, setup.parameters, settings);
  ASSERT_GT(offline.size(), 100U);

  auto session = setup.make_session();
  std::size_t compared = 0;
  std::uint64_t tick = 0;
  for (; tick + 1 < offline.size(); ++tick) {
    ASSERT_FALSE(session->manoeuvre_finished()) << name << ": the session ended before the manoeuvre, tick " << tick;
    session->tick(tick, {});
    const std::size_t sample = tick + 1;
    const emulator::VehicleOutputs& live = session->vehicle_outputs();
    // Exact equality: the same code on the same inputs, nothing may differ in the last bit.
    ASSERT_EQ(live.position_x, offline.position_x[sample]) << name << " sample " << sample;
    ASSERT_EQ(live.position_y, offline.position_y[sample]) << name << " sample " << sample;
    ASSERT_EQ(live.yaw_rate, offline.yaw_rate[sample]) << name << " sample " << sample;
    ASSERT_EQ(live.vehicle_speed, offline.speed[sample]) << name << " sample " << sample;
    ASSERT_EQ(live.steering_wheel_angle, offline.steering_wheel_angle[sample]) << name << " sample " << sample;
    ++compared;
  }
  EXPECT_EQ(compared + 1, offline.size()) << name << ": every step of the manoeuvre compared";
  expect_pause_then_end(*session, tick, setup.options, name);
}

TEST(LiveScenario, StepSteerFollowsTheOfflineTrajectoryToTheBit) { expect_same_trajectory("step_steer"); }

TEST(LiveScenario, DoubleLaneChangeWithThePathFollowerFollowsTheOfflineTrajectoryToTheBit) {
  expect_same_trajectory("double_lane_change");
}

TEST(LiveScenario, AbsBrakingOnSplitMuFollowsTheOfflineTrajectoryToTheBit) {
  // The ideal-ABS stand-in (EscRequest) and a split-mu road: the driver's brake request reaches the
  // model because no ECU request from the bus is active.
  expect_same_trajectory("split_mu_braking");
}

TEST(LiveScenario, ScenarioOptionsChangeTheManoeuvre) {
  expect_same_trajectory("step_steer", {{"speed", 60.0}});
  const hil::Setup slow = load_setup(scenario_setup("step_steer", {{"speed", 60.0}}));
  EXPECT_NEAR(slow.session_options.scenario->first_run.initial_speed, 60.0 / 3.6, 1e-12);
}

// A driver frame on the bus: ignored by default (the built-in driver steers), obeyed with
// --driver-override while its message is fresh (here: held straight ahead all through the step steer).
double final_steering_angle(bool driver_override) {
  SetupOptions options = scenario_setup("step_steer");
  options.driver_override = driver_override;
  const hil::Setup setup = load_setup(options);
  auto session = setup.make_session();
  std::uint64_t tick = 0;
  for (std::uint64_t counter = 0; !session->manoeuvre_finished(); ++tick) {
    std::vector<can::TimedFrame> received;
    if (tick % 10 == 0) {
      received.push_back({input_frame("DRIVER_STEERING", {{"SteeringWheelAngleCommand", 0.0}}, counter++), {}});
    }
    session->tick(tick, received);
  }
  EXPECT_GT(tick, 1000U);
  return session->vehicle_outputs().steering_wheel_angle;
}

TEST(LiveScenario, BusDriverFramesAreIgnoredUnlessDriverOverride) {
  EXPECT_GT(std::fabs(final_steering_angle(false)), 0.1) << "rad: the step steer's angle, the bus frames ignored";
  EXPECT_LT(std::fabs(final_steering_angle(true)), 1e-3) << "rad: the bus driver's straight ahead wins";
}

TEST(LiveScenario, TheDrivenTickAllocatesNothing) {
  // The loop thread must not allocate (docs/design.md, Threads): the driver stage included (speed
  // controller, path follower, the ABS stand-in of split_mu_braking).
  for (const char* name : {"double_lane_change", "split_mu_braking"}) {
    const hil::Setup setup = load_setup(scenario_setup(name));
    auto session = setup.make_session();
    for (std::uint64_t tick = 0; tick < 100; ++tick) session->tick(tick, {});
    std::size_t allocations = 0;
    {
      test_support::AllocationCounter counter;
      for (std::uint64_t tick = 100; tick < 3000 && !session->manoeuvre_finished(); ++tick) session->tick(tick, {});
      allocations = counter.allocations();
    }
    EXPECT_EQ(allocations, 0U) << name;
  }
}

TEST(LiveScenario, SpeedAndFrictionBesideAScenarioAreRefusedNotSilentlyOverridden) {
  // The scenario sets its start speed and road; a --speed or --friction the run would ignore must
  // not look as if it acted.
  SetupOptions speed = scenario_setup("step_steer");
  speed.speed_kmh = 50.0;
  EXPECT_THROW(load_setup(speed), SetupError);
  SetupOptions friction = scenario_setup("step_steer");
  friction.friction = 0.5;
  EXPECT_THROW(load_setup(friction), SetupError);
}

TEST(LiveScenario, DriverOverrideWithoutAScenarioIsRefused) {
  SetupOptions options;
  options.driver_override = true;
  EXPECT_THROW(load_setup(options), SetupError);
}

TEST(LiveScenario, ARecordedLiveScenarioRunEndsWithTheManoeuvreAndReplaysToZeroDifferences) {
  ScratchDirectory directory("live-scenario");
  const hil::Setup setup = load_setup(scenario_setup("step_steer", {{"speed", 70.0}}));
  auto session = setup.make_session();
  RecorderOptions record;
  record.directory = directory.path() / "run";
  record.step = session->step();
  Recorder recorder(record, make_recording_config(setup, {"vcan0"}));
  LiveOptions live;
  live.lock_step_timeout = std::chrono::milliseconds(20);  // no ECU: one timeout, then as fast as it goes
  LiveRunner runner(*session, live, nullptr, &recorder);
  SilentBus bus;
  const LiveResult result = runner.run(bus);
  const RecorderStatistics recorded = recorder.stop("manoeuvre");
  EXPECT_EQ(result.loop.reason, realtime::StopReason::callback_returned_false) << "ended by the manoeuvre";
  EXPECT_TRUE(session->manoeuvre_finished());
  EXPECT_GT(recorded.ticks, 1000U);

  const std::string config = read_file(directory.path() / "run" / recording_config_file);
  EXPECT_NE(config.find("[scenario]"), std::string::npos) << config;
  EXPECT_NE(config.find("name = 'step_steer'"), std::string::npos) << config;
  EXPECT_NE(config.find("'speed' = 70"), std::string::npos) << config;

  const OutputComparison comparison = check_recording(directory.path() / "run");
  EXPECT_TRUE(comparison.identical()) << comparison.differing << " differing, " << comparison.missing << " missing";
  EXPECT_GT(comparison.compared, 1000U);
  // And as a user replays it: the driver is re-created from config.toml alone.
  const CommandResult replay = run_hilemu("replay '" + (directory.path() / "run").string() + "' --check");
  EXPECT_EQ(replay.status, 0) << replay.output;

  // The pause after the run is recorded; a value outside [0, 600] s is a located error, an absent
  // key (a recording made before the pause existed) is 0, which for a single run changes no output:
  // the last commands are held after the run either way.
  const std::string pause_key = "between_runs_s = 0.25";
  const std::size_t pause_at = config.find(pause_key);
  ASSERT_NE(pause_at, std::string::npos) << config;
  std::string edited = config;
  edited.replace(pause_at, pause_key.size(), "between_runs_s = -1");
  write_file(directory.path() / "run" / recording_config_file, edited);
  const CommandResult refused = run_hilemu("replay '" + (directory.path() / "run").string() + "' --check");
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_NE(refused.output.find("'options.between_runs_s' = -1 is outside"), std::string::npos) << refused.output;
  edited = config;
  edited.erase(pause_at, pause_key.size() + 1);
  write_file(directory.path() / "run" / recording_config_file, edited);
  EXPECT_TRUE(check_recording(directory.path() / "run").identical()) << "absent: no pause";

  // Without the scenario in config.toml, the replay's vehicle is not driven: differences.
  std::string stripped = config.substr(0, config.find("\n[scenario]")) + config.substr(config.find("\n[result]"));
  write_file(directory.path() / "run" / recording_config_file, stripped);
  EXPECT_FALSE(check_recording(directory.path() / "run").identical());
}

// Where step_steer's analysis ran, and how often (the definition's analyse, wrapped).
std::thread::id analysed_on;
int analyses = 0;
decltype(emulator::manoeuvres::ScenarioDefinition::analyse) step_steer_analyse = nullptr;
void observed_analyse(const emulator::manoeuvres::ScenarioContext& context,
                      const emulator::manoeuvres::Manoeuvre& manoeuvre,
                      const emulator::manoeuvres::Recording& recording, emulator::manoeuvres::Summary& summary) {
  analysed_on = std::this_thread::get_id();
  ++analyses;
  step_steer_analyse(context, manoeuvre, recording, summary);
}

// A run's analysis (filters and metrics over its whole recording) takes milliseconds, and the live
// loop's step is 1 ms: it must not run inside the tick that ends the run. With the pause between
// runs it runs on a thread of its own; with none (0 s: recordings made before the pause existed) in
// the tick, as it always did. The metrics are the same bits either way, and the scenario ends with
// the pause.
TEST(LiveScenario, ARunIsAnalysedOffTheLoopsThreadDuringThePauseToTheSameMetrics) {
  std::vector<emulator::manoeuvres::Metric> metrics[2];
  std::uint64_t ticks[2] = {0, 0};
  const double pauses[2] = {0.25, 0.0};
  for (int k = 0; k < 2; ++k) {
    SetupOptions options = scenario_setup("step_steer");
    options.between_runs = pauses[k];
    hil::Setup setup = load_setup(options);
    ScenarioDrive drive = *setup.session_options.scenario;
    emulator::manoeuvres::ScenarioDefinition definition = *drive.definition;
    step_steer_analyse = definition.analyse;
    definition.analyse = observed_analyse;
    drive.definition = &definition;
    setup.session_options.scenario = std::make_shared<const ScenarioDrive>(drive);
    auto session = setup.make_session();
    analyses = 0;
    analysed_on = {};
    while (!session->manoeuvre_finished() && ticks[k] < 100'000) session->tick(ticks[k]++, {});
    ASSERT_TRUE(session->manoeuvre_finished());
    session->finish();
    EXPECT_EQ(analyses, 1) << "pause " << pauses[k];
    if (pauses[k] > 0.0) {
      EXPECT_NE(analysed_on, std::this_thread::get_id()) << "analysed inside the tick";
    } else {
      EXPECT_EQ(analysed_on, std::this_thread::get_id()) << "without a pause, inside the tick as before";
    }
    emulator::manoeuvres::Summary summary;
    session->scenario_series()->summarise(summary);
    metrics[k] = summary.metrics;
  }
  EXPECT_EQ(ticks[0], ticks[1] + 250) << "the pause: 0.25 s of 1 ms ticks";
  ASSERT_EQ(metrics[0].size(), metrics[1].size());
  ASSERT_FALSE(metrics[0].empty());
  for (std::size_t i = 0; i < metrics[0].size(); ++i) {
    EXPECT_EQ(metrics[0][i].name, metrics[1][i].name);
    if (!std::isnan(metrics[1][i].value)) {
      EXPECT_EQ(metrics[0][i].value, metrics[1][i].value) << metrics[0][i].name;
    }
  }
}

// A test script driving a series through the control socket must tell a run in progress from the
// pause after it (the car held, the run being analysed): status says so in scenario.between_runs.
TEST(LiveScenario, ControlStatusTellsThePauseBetweenRunsFromARunInProgress) {
  SetupOptions options = scenario_setup("step_steer");
  options.between_runs = 0.25;
  const hil::Setup setup = load_setup(options);
  auto session = setup.make_session();
  auto status_of = [&](std::uint64_t tick) {
    std::string id;
    std::unique_ptr<control::Command> command = control::parse_command("{\"command\": \"status\"}", setup, id);
    control::answer_read(*session, *command, tick);
    return nlohmann::json::parse(control::format_answer(*command)).at("scenario");
  };
  std::uint64_t tick = 0;
  session->tick(tick++, {});
  const nlohmann::json driving = status_of(tick - 1);
  EXPECT_EQ(driving.at("running"), true) << driving.dump();
  EXPECT_EQ(driving.at("between_runs"), false) << driving.dump();
  EXPECT_EQ(driving.at("runs"), 1) << driving.dump();
  while (!session->between_runs() && tick < 100'000) session->tick(tick++, {});
  ASSERT_TRUE(session->between_runs());
  const nlohmann::json pause = status_of(tick - 1);
  EXPECT_EQ(pause.at("between_runs"), true) << pause.dump();
  EXPECT_EQ(pause.at("runs"), 1) << pause.dump();
  while (!session->manoeuvre_finished() && tick < 100'000) session->tick(tick++, {});
  const nlohmann::json done = status_of(tick - 1);
  EXPECT_EQ(done.at("between_runs"), false) << done.dump();
  EXPECT_EQ(done.at("finished"), true) << done.dump();
  std::printf("status: driving %s; pause %s; done %s\n", driving.dump().c_str(), pause.dump().c_str(),
              done.dump().c_str());
  session->finish();
}

// A series live (FMVSS 126, six SIS runs, A, both SWD series): the session resets the vehicle between
// runs within the process and analyses each run in the pause after it, with the same series code as offline.
// With no ECU on the bus the live runs are the offline runs to the bit, so every table entry, A and
// the verdict must be equal exactly, not nearly.
emulator::manoeuvres::Summary expect_series_as_offline(double esc) {
  const hil::Setup setup = load_setup(scenario_setup("fmvss126", {{"esc", esc}}));
  EXPECT_TRUE(setup.session_options.scenario->series);
  const ScenarioDrive& drive = *setup.session_options.scenario;
  const emulator::manoeuvres::ScenarioResult offline =
      emulator::manoeuvres::run_scenario(*drive.definition, setup.parameters, drive.settings, {{"esc", esc}});

  auto session = setup.make_session();
  std::uint64_t tick = 0;
  while (!session->manoeuvre_finished() && tick < 2'000'000) session->tick(tick++, {});
  EXPECT_TRUE(session->manoeuvre_finished()) << "the series ended";
  emulator::manoeuvres::Summary live;
  session->scenario_series()->summarise(live);
  EXPECT_EQ(live.verdict, offline.summary.verdict);
  EXPECT_EQ(live.passed, offline.summary.passed);
  EXPECT_EQ(live.tables.size(), offline.summary.tables.size());
  for (std::size_t t = 0; t < std::min(live.tables.size(), offline.summary.tables.size()); ++t) {
    EXPECT_EQ(live.tables[t].labels, offline.summary.tables[t].labels);
    EXPECT_EQ(live.tables[t].rows, offline.summary.tables[t].rows) << live.tables[t].name;
  }
  EXPECT_EQ(live.find("a")->value, offline.summary.find("a")->value);
  // One reset per run: 6 SIS runs and both SWD series; each run begins at a later tick.
  const auto& starts = session->scenario_run_ticks();
  EXPECT_EQ(starts.size(), session->scenario_series()->runs_finished());
  EXPECT_EQ(starts.size(), 6 + live.tables[1].rows.size());
  for (std::size_t run = 1; run < starts.size(); ++run) EXPECT_GT(starts[run], starts[run - 1] + 1000) << run;
  return live;
}

TEST(LiveScenario, TheFmvss126SeriesWithTheEscStandInRunsLiveAndPassesAsOffline) {
  const emulator::manoeuvres::Summary live = expect_series_as_offline(1.0);
  EXPECT_EQ(live.passed, std::optional<bool>(true)) << live.verdict;
}

TEST(LiveScenario, TheFmvss126SeriesWithoutEscRunsLiveAndFailsAsOffline) {
  // semar_t (the default vehicle) spins in the large sine-with-dwell runs without ESC (docs/validation.md).
  const emulator::manoeuvres::Summary live = expect_series_as_offline(0.0);
  EXPECT_EQ(live.passed, std::optional<bool>(false)) << live.verdict;
}

TEST(LiveScenario, ASeriesCutShortIsIncompleteNotPassed) {
  // --duration shorter than the series: the verdict must not claim a pass from the runs so far.
  const hil::Setup setup = load_setup(scenario_setup("fmvss126", {{"esc", 1.0}}));
  auto session = setup.make_session();
  for (std::uint64_t tick = 0; tick < 60'000; ++tick) session->tick(tick, {});
  EXPECT_FALSE(session->manoeuvre_finished());
  emulator::manoeuvres::Summary live;
  session->scenario_series()->summarise(live);
  EXPECT_EQ(live.passed, std::optional<bool>(false));
  EXPECT_EQ(live.verdict.rfind("INCOMPLETE", 0), 0U) << live.verdict;
}

TEST(LiveScenario, ARecordedFmvss126SeriesReplaysToZeroDifferencesWithTheSameVerdict) {
  // The resets between runs are decided by the series code from the model's state, which replay
  // reproduces from the recorded ticks and frames: the replay resets at the same ticks, sends the same
  // bytes and reports the same verdict (exit status 1 without ESC: the negative verdict, as the run).
  for (const double esc : {1.0, 0.0}) {
    ScratchDirectory directory("live-series");
    const hil::Setup setup = load_setup(scenario_setup("fmvss126", {{"esc", esc}}));
    auto session = setup.make_session();
    RecorderOptions record;
    record.directory = directory.path() / "run";
    record.step = session->step();
    record.wait_when_full = true;  // lock-step, as hilemu run --lock-step --record: never a dropped tick
    Recorder recorder(record, make_recording_config(setup, {"vcan0"}));
    LiveOptions live;
    live.lock_step_timeout = std::chrono::milliseconds(20);
    LiveRunner runner(*session, live, nullptr, &recorder);
    SilentBus bus;
    const LiveResult result = runner.run(bus);
    recorder.stop("manoeuvre");
    EXPECT_EQ(result.loop.reason, realtime::StopReason::callback_returned_false) << "ended with the series";
    ASSERT_TRUE(session->manoeuvre_finished());

    const OutputComparison comparison = check_recording(directory.path() / "run");
    EXPECT_TRUE(comparison.identical()) << comparison.differing << " differing, " << comparison.missing << " missing";
    const CommandResult replay = run_hilemu("replay '" + (directory.path() / "run").string() + "' --check");
    EXPECT_EQ(replay.status, esc == 1.0 ? 0 : 1) << replay.output;
    EXPECT_NE(replay.output.find(esc == 1.0 ? ": PASS: 52 of 52" : ": FAIL: "), std::string::npos) << replay.output;
    EXPECT_NE(replay.output.find("identical"), std::string::npos) << replay.output;
  }
}

}  // namespace
}  // namespace hilemu::hil
