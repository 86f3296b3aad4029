// The deterministic core as the emulator runs it tick by tick: what is applied when, what is
// refused, what an ECU receives back, and that the same input gives the same bytes.

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "emulator/parameter_loader.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/hilemu/core_support.hpp"

namespace hilemu::hil {
namespace {

using namespace testing;
constexpr double degree = 3.141592653589793 / 180.0;

constexpr std::uint32_t steering_angle_sensor = 0x220;
constexpr std::uint32_t yaw_accel = 0x210;
constexpr std::uint32_t wheel_speeds = 0x200;
constexpr std::uint32_t status_id = 0x3F0;

std::vector<Frame> run_tick(Session& session, std::uint64_t index, std::vector<Frame> frames = {}) {
  std::vector<can::TimedFrame> received;
  for (const Frame& frame : frames) received.push_back({frame, {}});
  return testing::frames_of(session.tick(index, received));
}

Frame steering(double angle_deg, std::uint64_t counter) {
  return input_frame("DRIVER_STEERING", {{"SteeringWheelAngleCommand", angle_deg}}, counter);
}

std::string shipped_mapping_text() {
  std::ifstream file(source_path("dbc/hilemu_vehicle.mapping.toml"));
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

SignalMapping shipped_mapping_with(const std::string& line, const std::string& replacement) {
  std::string text = shipped_mapping_text();
  const auto at = text.find(line);
  if (at == std::string::npos) throw std::runtime_error("line not in the shipped mapping: " + line);
  text.replace(at, line.size(), replacement);
  auto result = parse_mapping(text, "modified.mapping.toml", vehicle_database());
  if (!result.ok()) throw std::runtime_error(result.errors.front());
  return std::move(*result.mapping);
}

TEST(Session, AFrameIsAppliedInTheTickThatTakesItAndTheSensorFrameOfThatTickShowsIt) {
  auto session = make_session(50.0 / 3.6);
  run_tick(*session, 0);
  run_tick(*session, 1);
  // Tick 2 is the steering angle sensor's slot (phase 2 ms): the frame taken in tick 2 is in it.
  const auto sent = run_tick(*session, 2, {steering(90.0, 0)});
  const auto sensor = frames_with_id(sent, steering_angle_sensor);
  ASSERT_EQ(sensor.size(), 1U);
  EXPECT_NEAR(decoded(sensor[0], "STEERING_ANGLE_SENSOR", "SteeringWheelAngle"), 90.0, 0.05);
  EXPECT_NEAR(session->vehicle_inputs().steering_wheel_angle, 90.0 * degree, 1e-9);
}

TEST(Session, RefusedFramesAreCountedPerReasonAndNeverApplied) {
  NoticeCollector notices;
  auto session = make_session(50.0 / 3.6, 0.001, &notices);
  run_tick(*session, 0, {steering(10.0, 0)});
  Frame bad_crc = steering(50.0, 1);
  bad_crc.data[0] ^= 0x01;
  Frame short_frame = steering(50.0, 1);
  short_frame.length = 7;
  Frame unknown = steering(50.0, 1);
  unknown.id = 0x555;
  run_tick(*session, 1, {bad_crc, steering(50.0, 0) /* repeated counter */, steering(50.0, 5) /* skipped */});
  run_tick(*session, 2, {short_frame, unknown});
  EXPECT_NEAR(session->vehicle_inputs().steering_wheel_angle, 10.0 * degree, 1e-9) << "no refused frame was applied";

  const auto& statistics = session->inputs().statistics();
  EXPECT_EQ(statistics.bad_crc, 1U);
  EXPECT_EQ(statistics.bad_counter, 2U);
  EXPECT_EQ(statistics.wrong_length, 1U);
  EXPECT_EQ(statistics.unknown_id, 1U);
  EXPECT_EQ(statistics.applied, 1U);
  const auto& steering_statistics = session->inputs().statistics(0);
  EXPECT_EQ(steering_statistics.repeated_counter, 1U);
  EXPECT_EQ(steering_statistics.skipped_counter, 1U);
  EXPECT_EQ(notices.count(NoticeKind::bad_crc), 1U);
  EXPECT_EQ(notices.count(NoticeKind::unknown_id), 1U);

  // After a counter jump the new value is the reference: 6 follows 5.
  run_tick(*session, 3, {steering(20.0, 6)});
  EXPECT_NEAR(session->vehicle_inputs().steering_wheel_angle, 20.0 * degree, 1e-9);

  // The receive-error page of the status frame (page 1, second transmission, tick 107).
  std::vector<Frame> status;
  for (std::uint64_t tick = 4; tick <= 107; ++tick) {
    for (const Frame& frame : run_tick(*session, tick)) {
      if (frame.id == status_id) status.push_back(frame);
    }
  }
  ASSERT_EQ(status.size(), 2U);
  EXPECT_EQ(decoded(status[1], "EMULATOR_STATUS", "StatusPage"), 1.0);
  EXPECT_EQ(decoded(status[1], "EMULATOR_STATUS", "BadCrcCount"), 1.0);
  EXPECT_EQ(decoded(status[1], "EMULATOR_STATUS", "BadCounterCount"), 2.0);
  EXPECT_EQ(decoded(status[1], "EMULATOR_STATUS", "WrongLengthCount"), 1.0);
  EXPECT_EQ(decoded(status[1], "EMULATOR_STATUS", "UnknownIdCount"), 1.0);
}

TEST(Session, TheEscStatusFrameOfTheExampleEcuIsIgnoredNotCountedAsUnknownOrRefused) {
  // ESC_STATUS (0x122) is in the shipped DBC for the test bench (tools/example_ecu.py sends it every
  // 100 ms); the mapping does not read it. An ECU's own status on the bus must not show up as an
  // unknown id or a refused frame, or a healthy bench would report receive errors.
  NoticeCollector notices;
  auto session = make_session(50.0 / 3.6, 0.001, &notices);
  Frame status;
  status.id = 0x122;
  status.length = 8;
  status.data = {0xA5, 0x13, 0x03, 0x10};
  run_tick(*session, 0, {steering(10.0, 0), status});
  run_tick(*session, 1, {status});
  const auto& statistics = session->inputs().statistics();
  EXPECT_EQ(statistics.not_an_input, 2U);
  EXPECT_EQ(statistics.unknown_id, 0U);
  EXPECT_EQ(statistics.rejected(), 0U);
  EXPECT_EQ(statistics.applied, 1U);
  for (const Notice& notice : notices.notices) EXPECT_NE(notice.frame.id, 0x122U) << "no notice (log line) for it";
}

TEST(Session, RemoteAndFdFramesOfAnInputIdAreWrongFormat) {
  auto session = make_session();
  Frame remote = steering(5.0, 0);
  remote.remote = true;
  Frame fd = steering(5.0, 0);
  fd.fd = true;
  run_tick(*session, 0, {remote, fd});
  EXPECT_EQ(session->inputs().statistics().wrong_length, 2U);
}

TEST(Session, AnInputThatStopsReachesItsFailSafeAfterItsTimeoutAndComesBack) {
  NoticeCollector notices;
  auto session = make_session(50.0 / 3.6, 0.001, &notices);
  run_tick(*session, 10, {steering(30.0, 0)});
  for (std::uint64_t tick = 11; tick <= 110; ++tick) run_tick(*session, tick);
  // 100 ms timeout at 1 ms ticks: tick 110 is exactly 100 ms after the frame, still in time.
  EXPECT_EQ(session->inputs().health(0), InputHealth::fresh);
  EXPECT_NEAR(session->vehicle_inputs().steering_wheel_angle, 30.0 * degree, 1e-9);
  run_tick(*session, 111);
  EXPECT_EQ(session->inputs().health(0), InputHealth::timed_out);
  EXPECT_EQ(session->vehicle_inputs().steering_wheel_angle, 0.0) << "fail-safe: wheel straight";
  EXPECT_EQ(session->status().state, EmulatorState::degraded);
  EXPECT_EQ(session->status().input_timed_out[0], 1U);
  EXPECT_EQ(notices.count(NoticeKind::input_timed_out), 1U);

  // Frames return, with a counter that does not follow the last one: taken after a timeout.
  run_tick(*session, 150, {steering(-15.0, 9)});
  EXPECT_EQ(session->inputs().health(0), InputHealth::fresh);
  EXPECT_NEAR(session->vehicle_inputs().steering_wheel_angle, -15.0 * degree, 1e-9);
  EXPECT_EQ(session->inputs().statistics(0).timeouts, 1U);
  EXPECT_EQ(notices.count(NoticeKind::input_received), 2U);
}

TEST(Session, HoldFailSafeKeepsTheGearAndStartingLastsUntilTheDriverIsHeard) {
  auto session = make_session(20.0 / 3.6);
  EXPECT_EQ(session->status().state, EmulatorState::starting);
  EXPECT_EQ(session->vehicle_inputs().direction, emulator::DirectionRequest::drive) << "initial = D";
  const Frame reverse = input_frame("DRIVER_PEDALS", {{"GearRequest", 1}}, 0);
  run_tick(*session, 0, {steering(0.0, 0), reverse});
  EXPECT_EQ(session->status().state, EmulatorState::running);
  EXPECT_EQ(session->vehicle_inputs().direction, emulator::DirectionRequest::reverse);
  for (std::uint64_t tick = 1; tick <= 200; ++tick) run_tick(*session, tick);
  EXPECT_EQ(session->inputs().health(1), InputHealth::timed_out);
  EXPECT_EQ(session->vehicle_inputs().direction, emulator::DirectionRequest::reverse) << "fail_safe = hold";
}

TEST(Session, EachOutputGoesOutOnItsOwnCycleAndPhaseWithCountersAndValidCrcs) {
  auto session = make_session(30.0 / 3.6);
  std::map<std::uint32_t, std::vector<std::uint64_t>> ticks_of;
  std::map<std::uint32_t, std::vector<Frame>> frames_of;
  for (std::uint64_t tick = 0; tick < 1000; ++tick) {
    for (const Frame& frame : run_tick(*session, tick)) {
      ticks_of[frame.id].push_back(tick);
      frames_of[frame.id].push_back(frame);
    }
  }
  ASSERT_EQ(ticks_of[wheel_speeds].size(), 100U);
  EXPECT_EQ(ticks_of[wheel_speeds][0], 0U);
  EXPECT_EQ(ticks_of[wheel_speeds][1], 10U);
  EXPECT_EQ(ticks_of[yaw_accel][0], 1U);
  EXPECT_EQ(ticks_of[steering_angle_sensor][3], 32U);
  ASSERT_EQ(ticks_of[status_id].size(), 10U);
  EXPECT_EQ(ticks_of[status_id][1], 107U);

  for (const auto& output : vehicle_mapping().outputs) {
    const auto& frames = frames_of[output.message->id()];
    for (std::size_t index = 0; index < frames.size(); ++index) {
      const Frame& frame = frames[index];
      EXPECT_EQ(frame.length, output.message->length());
      if (output.e2e.counter) {
        EXPECT_EQ(output.message->signals()[output.e2e.counter->signal_index].extract_raw(frame), index % 16)
            << output.name << " counter +1 mod 16 per transmission";
      }
      if (output.e2e.crc) {
        EXPECT_EQ(frame.data[output.e2e.crc->crc_byte], protected_crc(*output.e2e.crc, frame.payload())) << output.name;
      }
    }
  }
  // Status pages in turn: Timing, ReceiveErrors, InputHealth, Timing, ...
  for (std::size_t index = 0; index < 4; ++index) {
    EXPECT_EQ(decoded(frames_of[status_id][index], "EMULATOR_STATUS", "StatusPage"), static_cast<double>(index % 3));
  }
  EXPECT_EQ(decoded(frames_of[status_id][0], "EMULATOR_STATUS", "TickCountLow"), 7.0);
  EXPECT_EQ(decoded(frames_of[status_id][3], "EMULATOR_STATUS", "TickCountLow"), static_cast<double>(307 % 256));
  // Wheel speeds at 30 km/h, coasting: within a few km/h and positive (magnitude).
  const double front_left = decoded(frames_of[wheel_speeds].back(), "WHEEL_SPEEDS", "WheelSpeedFL");
  EXPECT_GT(front_left, 25.0);
  EXPECT_LT(front_left, 30.5);
}

TEST(Session, SkippedTickIndicesStepTheModelThroughTheGapAndSendWhatFellDueInItOnceLate) {
  auto session = make_session(10.0);
  EXPECT_EQ(run_tick(*session, 0).size(), 1U) << "WHEEL_SPEEDS (phase 0)";
  // Ticks 1..4 skipped: the messages due then (phases 1..4) go out once, late, in tick 5 (with
  // GROUND_TRUTH_POSITION, due at 5 itself).
  EXPECT_EQ(run_tick(*session, 5).size(), 5U);
  EXPECT_EQ(frames_with_id(run_tick(*session, 25), wheel_speeds).size(), 1U) << "due at 10 and 20: sent once";
  EXPECT_EQ(session->model_steps(), 26U);
  EXPECT_NEAR(session->vehicle_outputs().time, 0.026, 1e-12);
  EXPECT_TRUE(run_tick(*session, 25).empty()) << "a tick index that does not advance is ignored";
}

TEST(Session, SkippedTickIndicesStepTheModelOncePerIndex) {
  auto session = make_session(10.0);
  run_tick(*session, 0);
  run_tick(*session, 5);
  EXPECT_EQ(session->model_steps(), 6U);
  EXPECT_NEAR(session->vehicle_outputs().time, 0.006, 1e-12);
  EXPECT_TRUE(run_tick(*session, 5).empty()) << "a tick index that does not advance is ignored";
}

TEST(Session, FinishSendsTheStatusPageWithStopping) {
  auto session = make_session();
  for (std::uint64_t tick = 0; tick < 20; ++tick) run_tick(*session, tick);
  const auto final_frames = testing::frames_of(session->finish());
  ASSERT_EQ(final_frames.size(), 1U);
  EXPECT_EQ(final_frames[0].id, status_id);
  EXPECT_EQ(decoded(final_frames[0], "EMULATOR_STATUS", "StatusPage"), 2.0);
  EXPECT_EQ(decoded(final_frames[0], "EMULATOR_STATUS", "EmulatorState"), 3.0) << "Stopping";
}

TEST(Session, EscPressureRequestsActOnlyWhileActiveAndBrakingTheLeftFrontYawsLeft) {
  const auto brake = [](bool active, std::uint64_t counter) {
    return input_frame("ESC_BRAKE_REQUEST", {{"BrakeRequestActive", active ? 1 : 0}, {"BrakePressureRequestFL", 40.0}},
                       counter);
  };
  auto session = make_session(80.0 / 3.6);
  for (std::uint64_t tick = 0; tick < 300; ++tick) {
    run_tick(*session, tick, tick % 10 == 0 ? std::vector<Frame>{brake(false, tick / 10)} : std::vector<Frame>{});
  }
  EXPECT_LT(session->vehicle_outputs().brake_pressure[0], 1.0) << "inactive requests are ignored";
  for (std::uint64_t tick = 300; tick < 800; ++tick) {
    run_tick(*session, tick, tick % 10 == 0 ? std::vector<Frame>{brake(true, tick / 10)} : std::vector<Frame>{});
  }
  const auto& outputs = session->vehicle_outputs();
  EXPECT_NEAR(outputs.brake_pressure[0], 40e5, 0.5e5) << "the requested 40 bar at the front-left caliper";
  EXPECT_LT(outputs.brake_pressure[1], 1.0);
  // Braking one left wheel pulls the car to the left: M_z = t/2 (F_X,fr - F_X,fl) > 0.
  EXPECT_GT(outputs.yaw_rate, 0.5 * degree);
}

TEST(Session, EpsAssistActsOnTheColumnWhileActive) {
  SessionOptions options;
  options.initial_speed = 30.0 / 3.6;
  options.steering_mode = emulator::SteeringInputMode::driver_torque;
  Session session(vehicle_database(), vehicle_mapping(), emulator::Vehicle(emulator::load_preset("semar_t"), 0.001),
                  options);
  const auto assist = [](bool active, std::uint64_t counter) {
    return input_frame("EPS_ASSIST_REQUEST", {{"AssistActive", active ? 1 : 0}, {"AssistTorqueRequest", 4.0}}, counter);
  };
  for (std::uint64_t tick = 0; tick < 500; ++tick) {
    run_tick(session, tick, tick % 10 == 0 ? std::vector<Frame>{assist(true, tick / 10)} : std::vector<Frame>{});
  }
  EXPECT_NEAR(session.vehicle_outputs().assist_torque, 4.0, 1e-9);
  EXPECT_GT(session.vehicle_outputs().steering_wheel_angle, 1.0 * degree) << "4 Nm of assist steers left, hands off";
}

TEST(Session, OutputValuesBeyondTheSignalRangeAreSaturatedAndCounted) {
  const SignalMapping mapping = shipped_mapping_with("signals.YawRate = \"yaw_rate\"",
                                                     "signals.YawRate = { output = \"yaw_rate\", offset = 500 }");
  NoticeCollector notices;
  auto session = make_session(0.0, 0.001, &notices, &mapping);
  std::vector<Frame> yaw;
  for (std::uint64_t tick = 0; tick < 100; ++tick) {
    for (const Frame& frame : run_tick(*session, tick)) {
      if (frame.id == yaw_accel) yaw.push_back(frame);
    }
  }
  ASSERT_EQ(yaw.size(), 10U);
  EXPECT_NEAR(decoded(yaw.back(), "YAW_ACCEL", "YawRate"), 300.0, 1e-9) << "the signal's maximum";
  EXPECT_EQ(session->outputs().saturated_values(), 10U);
  EXPECT_EQ(notices.count(NoticeKind::output_saturated), 10U);
}

TEST(Session, WrappedHeadingNeverReaches360EvenWhenRoundingWould) {
  const auto heading_of = [](const std::string& entry) {
    const SignalMapping mapping = shipped_mapping_with("signals.Heading = { output = \"heading\", wrap = 360 }", entry);
    auto session = make_session(0.0, 0.001, nullptr, &mapping);
    for (std::uint64_t tick = 0; tick < 4; ++tick) run_tick(*session, tick);
    const auto sent = run_tick(*session, 4);
    return decoded(frames_with_id(sent, 0x300).at(0), "GROUND_TRUTH_ATTITUDE", "Heading");
  };
  EXPECT_EQ(heading_of("signals.Heading = { output = \"heading\", scale = 0, offset = 359.996, wrap = 360 }"), 0.0);
  EXPECT_NEAR(heading_of("signals.Heading = { output = \"heading\", scale = 0, offset = -10, wrap = 360 }"), 350.0,
              1e-9);
  EXPECT_NEAR(heading_of("signals.Heading = { output = \"heading\", scale = 0, offset = 725.5, wrap = 360 }"), 5.5,
              1e-9);
}

// A pseudo-random but reproducible drive: steering, pedals, ESC requests, bad frames, gaps.
std::vector<std::vector<Frame>> scripted_inputs(std::size_t ticks) {
  std::mt19937 random(12345);
  std::uniform_real_distribution<double> angle(-200.0, 200.0);
  std::vector<std::vector<Frame>> schedule(ticks);
  std::uint64_t counter = 0;
  for (std::size_t tick = 0; tick < ticks; tick += 10) {
    if (tick > 3000 && tick < 3400) continue;  // a gap: timeout and recovery
    const double command = angle(random);
    schedule[tick].push_back(steering(command, counter));
    schedule[tick].push_back(input_frame("DRIVER_PEDALS", {{"AcceleratorPedal", 20.0}, {"GearRequest", 3}}, counter));
    if (tick % 70 == 0) {
      Frame bad = steering(command, counter + 3);
      bad.data[3] ^= 0x40;
      schedule[tick].push_back(bad);
    }
    if (tick > 1000) {
      schedule[tick].push_back(input_frame(
          "ESC_BRAKE_REQUEST",
          {{"BrakeRequestActive", 1}, {"BrakePressureRequestRR", static_cast<double>((tick / 10) % 30)}}, counter));
    }
    ++counter;
  }
  return schedule;
}

std::vector<Frame> run_schedule(const std::vector<std::vector<Frame>>& schedule, TimingFigures timing = {}) {
  auto session = make_session(60.0 / 3.6);
  session->set_timing(timing);
  std::vector<Frame> all;
  for (std::size_t tick = 0; tick < schedule.size(); ++tick) {
    if (tick % 500 == 499) continue;  // skipped ticks (an overrun policy skip)
    const auto sent = run_tick(*session, tick, schedule[tick]);
    all.insert(all.end(), sent.begin(), sent.end());
  }
  const auto final_frames = testing::frames_of(session->finish());
  all.insert(all.end(), final_frames.begin(), final_frames.end());
  return all;
}

TEST(Session, TheSameFramesInTheSameTicksGiveByteIdenticalOutput) {
  const auto schedule = scripted_inputs(6000);
  const TimingFigures timing{42e-6, 80e-6, 3, 1};
  const auto first = run_schedule(schedule, timing);
  const auto second = run_schedule(schedule, timing);
  ASSERT_GT(first.size(), 3000U);
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t index = 0; index < first.size(); ++index) {
    ASSERT_EQ(first[index], second[index]) << "frame " << index << " differs";
  }
  // And the drive did something: the yaw rate moved.
  bool yawed = false;
  for (const Frame& frame : frames_with_id(first, yaw_accel))
    yawed = yawed || std::fabs(decoded(frame, "YAW_ACCEL", "YawRate")) > 1.0;
  EXPECT_TRUE(yawed);
}

TEST(Session, ATickAllocatesNothingWhateverItReceives) {
  const auto schedule = scripted_inputs(3000);
  std::vector<std::vector<can::TimedFrame>> timed(schedule.size());
  for (std::size_t tick = 0; tick < schedule.size(); ++tick) {
    for (const Frame& frame : schedule[tick]) timed[tick].push_back({frame, {}});
    Frame unknown = steering(1.0, 0);
    unknown.id = 0x7AB;
    timed[tick].push_back({unknown, {}});
  }
  CountingSink notices;
  auto session = make_session(60.0 / 3.6, 0.001, &notices);
  for (std::size_t tick = 0; tick < 10; ++tick) session->tick(tick, timed[tick]);  // first outputs() evaluation
  std::size_t allocations = 0;
  {
    test_support::AllocationCounter counter;
    for (std::size_t tick = 10; tick < timed.size(); ++tick) session->tick(tick, timed[tick]);
    session->set_timing({1e-5, 2e-5, 1, 0});
    session->finish();
    allocations = counter.allocations();
  }
  EXPECT_EQ(allocations, 0U);
  EXPECT_GT(notices.count, 3000U) << "the ticks did see bad frames and unknown ids";
}

}  // namespace
}  // namespace hilemu::hil
