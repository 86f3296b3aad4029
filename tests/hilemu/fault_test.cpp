// The fault stage of the session (hil/faults/, docs/faults.md): for every kind, the exact effect on
// the session's output frames against the same run without faults (which frames, at which ticks,
// which values), that a signal fault leaves counter and CRC valid (the ECU must see a plausible
// frame with a wrong value), that the same schedule gives the same bytes (seeded noise and drops),
// located errors for bad schedules, the live inject/clear API and no allocation per tick.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "emulator/parameter_loader.hpp"
#include "hil/faults/fault_json.hpp"
#include "hil/faults/fault_schedule.hpp"
#include "tests/hilemu/core_support.hpp"
#include "tests/support/allocation_counter.hpp"

namespace hilemu::hil {
namespace {

using namespace testing;

constexpr std::uint32_t wheel_speeds = 0x200;
constexpr std::uint32_t yaw_accel = 0x210;
constexpr std::uint32_t vehicle_speed = 0x230;
// YAW_ACCEL goes out at ticks 1, 11, 21, ... (phase 1 ms, cycle 10 ms); the windows below are
// [100, 200) unless a test says otherwise: its frames at ticks 101 .. 191, ten of them.
constexpr std::uint64_t window_start = 100;
constexpr std::uint64_t window_end = 200;

std::string read_text(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (text.empty()) ADD_FAILURE() << "cannot read " << path;
  return text;
}

faults::FaultContext context() { return {vehicle_mapping(), vehicle_database(), std::chrono::milliseconds(1)}; }

faults::FaultSchedule schedule_of(const std::string& text) {
  return faults::parse_fault_schedule(text, "faults.toml", context());
}

std::unique_ptr<Session> session_with(const std::string& schedule) {
  static const auto parameters = emulator::load_preset("semar_t");
  SessionOptions options;
  options.initial_speed = 20.0;
  if (!schedule.empty()) options.faults = std::make_shared<const faults::FaultSchedule>(schedule_of(schedule));
  return std::make_unique<Session>(vehicle_database(), vehicle_mapping(), emulator::Vehicle(parameters, 0.001),
                                   options);
}

// The driver's frames: steering 60 deg and pedals every 10 ms (so that the yaw rate moves).
std::vector<can::TimedFrame> driver_frames(std::uint64_t tick) {
  if (tick % 10 != 0) return {};
  const std::uint64_t counter = tick / 10;
  return {{input_frame("DRIVER_STEERING", {{"SteeringWheelAngleCommand", 60.0}}, counter), 0},
          {input_frame("DRIVER_PEDALS", {{"GearRequest", 3}, {"AcceleratorPedal", 10.0}}, counter), 0}};
}

struct Sent {
  std::uint64_t tick = 0;
  can::TimedFrame frame;
};

std::vector<Sent> run(Session& session, std::uint64_t ticks, std::uint64_t from = 0) {
  std::vector<Sent> sent;
  for (std::uint64_t tick = from; tick < from + ticks; ++tick) {
    for (const can::TimedFrame& frame : session.tick(tick, driver_frames(tick))) sent.push_back({tick, frame});
  }
  return sent;
}

std::vector<Sent> run(const std::string& schedule, std::uint64_t ticks = 300) {
  auto session = session_with(schedule);
  return run(*session, ticks);
}

std::vector<Sent> of_id(const std::vector<Sent>& sent, std::uint32_t id) {
  std::vector<Sent> selected;
  for (const Sent& entry : sent) {
    if (entry.frame.frame.id == id && !entry.frame.error_frame) selected.push_back(entry);
  }
  return selected;
}

bool in_window(std::uint64_t tick) { return tick >= window_start && tick < window_end; }

double yaw(const Frame& frame) { return decoded(frame, "YAW_ACCEL", "YawRate"); }

bool crc_valid(const Frame& frame, const std::string& message) {
  const OutputMapping& output = *vehicle_mapping().find_output(message);
  return protected_crc(*output.e2e.crc, frame.payload()) == frame.data[output.e2e.crc->crc_byte];
}

std::string signal_fault(const std::string& kind, const std::string& signal, const std::string& parameters) {
  return "[[fault]]\nname = \"f\"\nkind = \"" + kind + "\"\nsignal = \"" + signal + "\"\nstart = 0.1\nend = 0.2\n" +
         parameters + "\n";
}
std::string message_fault(const std::string& kind, const std::string& message, const std::string& parameters) {
  return "[[fault]]\nname = \"f\"\nkind = \"" + kind + "\"\nmessage = \"" + message + "\"\nstart = 0.1\nend = 0.2\n" +
         parameters + "\n";
}

// Pairs the frames of `id` of the two runs (the same ticks) and calls check(tick, baseline, faulted).
template <typename Check>
std::size_t compare(const std::vector<Sent>& baseline, const std::vector<Sent>& faulted, std::uint32_t id,
                    Check check) {
  const auto base = of_id(baseline, id);
  const auto fault = of_id(faulted, id);
  EXPECT_EQ(base.size(), fault.size());
  std::size_t in = 0;
  for (std::size_t index = 0; index < std::min(base.size(), fault.size()); ++index) {
    EXPECT_EQ(base[index].tick, fault[index].tick);
    if (in_window(base[index].tick)) {
      ++in;
      check(base[index].tick, base[index].frame.frame, fault[index].frame.frame);
    } else {
      EXPECT_EQ(base[index].frame.frame, fault[index].frame.frame) << "outside the window, tick " << base[index].tick;
    }
  }
  return in;
}

const std::vector<Sent>& baseline() {
  static const std::vector<Sent> frames = run("");
  return frames;
}

TEST(SignalFaults, OffsetShiftsThePhysicalValueInsideTheWindowOnlyAndTheCrcStaysValid) {
  const auto faulted = run(signal_fault("offset", "YAW_ACCEL.YawRate", "value = 1.5"));
  const std::size_t frames =
      compare(baseline(), faulted, yaw_accel, [](std::uint64_t, const Frame& base, const Frame& fault) {
        EXPECT_NEAR(yaw(fault) - yaw(base), 1.5, 0.0101);
        EXPECT_TRUE(crc_valid(fault, "YAW_ACCEL")) << "a signal fault is a plausible frame with a wrong value";
      });
  EXPECT_EQ(frames, 10U);
  // The yaw rate did move, so the offset is not hidden by a zero.
  EXPECT_GT(std::fabs(yaw(of_id(baseline(), yaw_accel)[15].frame.frame)), 1.0);
}

TEST(SignalFaults, StuckSendsTheValueAndStuckLastTheFirstValueOfTheWindow) {
  compare(baseline(), run(signal_fault("stuck", "WHEEL_SPEEDS.WheelSpeedFL", "value = 0")), wheel_speeds,
          [](std::uint64_t, const Frame& base, const Frame& fault) {
            EXPECT_EQ(decoded(fault, "WHEEL_SPEEDS", "WheelSpeedFL"), 0.0);
            EXPECT_GT(decoded(base, "WHEEL_SPEEDS", "WheelSpeedFL"), 50.0);
            EXPECT_EQ(decoded(fault, "WHEEL_SPEEDS", "WheelSpeedFR"), decoded(base, "WHEEL_SPEEDS", "WheelSpeedFR"));
          });
  const auto base = of_id(baseline(), yaw_accel);
  double first = 0.0;
  for (const Sent& sent : base) {
    if (sent.tick == 101) first = yaw(sent.frame.frame);
  }
  ASSERT_NE(first, yaw(base.back().frame.frame));
  compare(baseline(), run(signal_fault("stuck_last", "YAW_ACCEL.YawRate", "")), yaw_accel,
          [first](std::uint64_t, const Frame&, const Frame& fault) { EXPECT_EQ(yaw(fault), first); });
}

TEST(SignalFaults, GainDriftAndQuantiseTransformTheValue) {
  compare(baseline(), run(signal_fault("gain", "YAW_ACCEL.YawRate", "factor = 2")), yaw_accel,
          [](std::uint64_t, const Frame& base, const Frame& fault) { EXPECT_NEAR(yaw(fault), 2 * yaw(base), 0.0201); });
  // 10 deg/s from the start of the window (tick 100): +0.01 deg/s at tick 101, +0.91 at 191.
  compare(baseline(), run(signal_fault("drift", "YAW_ACCEL.YawRate", "rate = 10")), yaw_accel,
          [](std::uint64_t tick, const Frame& base, const Frame& fault) {
            EXPECT_NEAR(yaw(fault) - yaw(base), 10.0 * static_cast<double>(tick - window_start) * 0.001, 0.0101);
          });
  compare(baseline(), run(signal_fault("quantise", "VEHICLE_SPEED.VehicleSpeed", "step = 5")), vehicle_speed,
          [](std::uint64_t, const Frame& base, const Frame& fault) {
            const double value = decoded(fault, "VEHICLE_SPEED", "VehicleSpeed");
            EXPECT_NEAR(std::remainder(value, 5.0), 0.0, 1e-9);
            EXPECT_LE(std::fabs(value - decoded(base, "VEHICLE_SPEED", "VehicleSpeed")), 2.5 + 0.01);
          });
}

TEST(SignalFaults, NoiseIsSeededTheSameScheduleGivesTheSameBytesAnotherSeedOthers) {
  const std::string schedule = signal_fault("noise", "YAW_ACCEL.YawRate", "standard_deviation = 2");
  const auto first = run(schedule);
  const auto second = run(schedule);
  const auto reseeded = run("seed = 99\n" + schedule);
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t index = 0; index < first.size(); ++index)
    EXPECT_EQ(first[index].frame.frame, second[index].frame.frame);
  std::size_t changed = 0;
  double squares = 0.0;
  compare(baseline(), first, yaw_accel, [&](std::uint64_t, const Frame& base, const Frame& fault) {
    changed += yaw(fault) != yaw(base) ? 1 : 0;
    squares += (yaw(fault) - yaw(base)) * (yaw(fault) - yaw(base));
    EXPECT_TRUE(crc_valid(fault, "YAW_ACCEL"));
  });
  EXPECT_EQ(changed, 10U);
  EXPECT_GT(std::sqrt(squares / 10.0), 0.8);  // ten draws of sd 2
  EXPECT_LT(std::sqrt(squares / 10.0), 4.0);
  bool differs = false;
  const auto a = of_id(first, yaw_accel);
  const auto b = of_id(reseeded, yaw_accel);
  for (std::size_t index = 0; index < a.size(); ++index)
    differs = differs || !(a[index].frame.frame == b[index].frame.frame);
  EXPECT_TRUE(differs);
}

TEST(SignalFaults, DelaySendsTheValueOfTicksBefore) {
  // 20 ticks = two cycles: the frame at tick t carries the value the frame at t - 20 carried
  // (from the window's start on: before that, the value at the start).
  const auto base = of_id(baseline(), yaw_accel);
  std::map<std::uint64_t, double> value_at;
  for (const Sent& sent : base) value_at[sent.tick] = yaw(sent.frame.frame);
  compare(baseline(), run(signal_fault("delay", "YAW_ACCEL.YawRate", "ticks = 20")), yaw_accel,
          [&](std::uint64_t tick, const Frame&, const Frame& fault) {
            if (tick >= window_start + 20) {
              EXPECT_EQ(yaw(fault), value_at[tick - 20]) << tick;
            }
            EXPECT_TRUE(crc_valid(fault, "YAW_ACCEL"));
          });
}

std::vector<std::uint64_t> ticks_of(const std::vector<Sent>& sent) {
  std::vector<std::uint64_t> ticks;
  for (const Sent& entry : sent) ticks.push_back(entry.tick);
  return ticks;
}

std::vector<std::uint64_t> yaw_ticks(const std::string& schedule) { return ticks_of(of_id(run(schedule), yaw_accel)); }

std::vector<std::uint64_t> expected_yaw_ticks(const std::vector<std::uint64_t>& dropped) {
  std::vector<std::uint64_t> ticks;
  for (std::uint64_t tick = 1; tick < 300; tick += 10) {
    if (std::find(dropped.begin(), dropped.end(), tick) == dropped.end()) ticks.push_back(tick);
  }
  return ticks;
}

TEST(MessageFaults, DropAllEveryNthABurstAndStopLeaveOutExactlyThoseFrames) {
  EXPECT_EQ(yaw_ticks(message_fault("drop", "YAW_ACCEL", "")),
            expected_yaw_ticks({101, 111, 121, 131, 141, 151, 161, 171, 181, 191}));
  EXPECT_EQ(yaw_ticks(message_fault("drop", "YAW_ACCEL", "every = 3")), expected_yaw_ticks({121, 151, 181}));
  EXPECT_EQ(yaw_ticks(message_fault("drop", "YAW_ACCEL", "burst = 4")), expected_yaw_ticks({101, 111, 121, 131}));
  EXPECT_EQ(yaw_ticks(message_fault("stop", "YAW_ACCEL", "")),
            expected_yaw_ticks({101, 111, 121, 131, 141, 151, 161, 171, 181, 191}));
}

TEST(MessageFaults, ProbabilisticDropsAreSeededAndNearTheProbability) {
  const std::string schedule =
      "[[fault]]\nkind = \"drop\"\nmessage = \"YAW_ACCEL\"\nprobability = 0.3\nstart = 0\nend = 10\n";
  auto first = session_with(schedule);
  auto second = session_with(schedule);
  const auto a = ticks_of(of_id(run(*first, 10000), yaw_accel));
  const auto b = ticks_of(of_id(run(*second, 10000), yaw_accel));
  EXPECT_EQ(a, b);
  EXPECT_GT(a.size(), 650U);  // 1000 frames, 30 % lost: 700 expected (sd 14.5)
  EXPECT_LT(a.size(), 750U);
  EXPECT_EQ(first->faults().status().front().frames_affected, 1000U - a.size());
}

TEST(MessageFaults, DelayHoldsEachFrameBackByTicksWithItsBytes) {
  const auto faulted = of_id(run(message_fault("delay", "YAW_ACCEL", "ticks = 25")), yaw_accel);
  const auto base = of_id(baseline(), yaw_accel);
  std::vector<std::pair<std::uint64_t, Frame>> expected;
  for (const Sent& sent : base)
    expected.emplace_back(in_window(sent.tick) ? sent.tick + 25 : sent.tick, sent.frame.frame);
  std::sort(expected.begin(), expected.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  ASSERT_EQ(faulted.size(), expected.size());
  for (std::size_t index = 0; index < expected.size(); ++index) {
    EXPECT_EQ(faulted[index].tick, expected[index].first);
    EXPECT_EQ(faulted[index].frame.frame, expected[index].second) << "the delayed frame keeps the bytes it had";
  }
}

TEST(MessageFaults, RepeatSendsTheLastFrameBeforeTheWindowAgain) {
  const auto base = of_id(baseline(), yaw_accel);
  Frame before;
  for (const Sent& sent : base) {
    if (sent.tick == 91) before = sent.frame.frame;
  }
  EXPECT_EQ(compare(baseline(), run(message_fault("repeat", "YAW_ACCEL", "")), yaw_accel,
                    [&](std::uint64_t, const Frame&, const Frame& fault) { EXPECT_EQ(fault, before); }),
            10U);
}

TEST(MessageFaults, FreezeCounterRepeatsTheCounterWithAValidCrcCorruptCrcBreaksOnlyTheCrc) {
  const OutputMapping& output = *vehicle_mapping().find_output("YAW_ACCEL");
  const dbc::Signal& counter = output.message->signals()[output.e2e.counter->signal_index];
  std::uint64_t frozen = 99;
  compare(baseline(), run(message_fault("freeze_counter", "YAW_ACCEL", "")), yaw_accel,
          [&](std::uint64_t, const Frame& base, const Frame& fault) {
            if (frozen == 99) frozen = counter.extract_raw(base);
            EXPECT_EQ(counter.extract_raw(fault), frozen);
            EXPECT_TRUE(crc_valid(fault, "YAW_ACCEL")) << "only the counter is wrong";
            EXPECT_EQ(yaw(fault), yaw(base));
          });
  compare(baseline(), run(message_fault("corrupt_crc", "YAW_ACCEL", "")), yaw_accel,
          [&](std::uint64_t, const Frame& base, const Frame& fault) {
            const std::uint32_t byte = output.e2e.crc->crc_byte;
            EXPECT_EQ(fault.data[byte], base.data[byte] ^ 0xFF);
            EXPECT_FALSE(crc_valid(fault, "YAW_ACCEL"));
            Frame repaired = fault;
            repaired.data[byte] = base.data[byte];
            EXPECT_EQ(repaired, base);
          });
}

TEST(MessageFaults, WrongLengthSendsThatManyBytes) {
  compare(baseline(), run(message_fault("wrong_length", "YAW_ACCEL", "length = 3")), yaw_accel,
          [&](std::uint64_t, const Frame& base, const Frame& fault) {
            EXPECT_EQ(fault.length, 3);
            EXPECT_TRUE(std::equal(fault.data.begin(), fault.data.begin() + 3, base.data.begin()));
          });
}

TEST(BusFaults, ErrorFramesAndAFloodGoOutAtTheirRateFromTheStartOfTheWindow) {
  const auto faulted =
      run("[[fault]]\nkind = \"error_frames\"\nrate = 100\nstart = 0.1\nend = 0.2\n"
          "[[fault]]\nkind = \"flood\"\nrate = 2000\nstart = 0.1\nduration = 0.1\n");
  std::vector<std::uint64_t> error_ticks;
  std::vector<std::uint64_t> flood_ticks;
  for (const Sent& sent : faulted) {
    if (sent.frame.error_frame) {
      error_ticks.push_back(sent.tick);
      EXPECT_EQ(sent.frame.frame.id, 0x004U) << "CAN_ERR_CRTL by default";
    } else if (sent.frame.frame.id == 0x7FF) {
      EXPECT_EQ(sent.frame.frame.data[0] + 256 * sent.frame.frame.data[1], static_cast<int>(flood_ticks.size()))
          << "the flood's frames carry their number";
      flood_ticks.push_back(sent.tick);
    }
  }
  EXPECT_EQ(error_ticks, (std::vector<std::uint64_t>{100, 110, 120, 130, 140, 150, 160, 170, 180, 190}));
  ASSERT_EQ(flood_ticks.size(), 200U);  // 2 per 1 ms tick
  EXPECT_EQ(flood_ticks.front(), 100U);
  EXPECT_EQ(flood_ticks.back(), 199U);
  // The vehicle's own frames are unchanged.
  EXPECT_EQ(of_id(faulted, yaw_accel).size(), of_id(baseline(), yaw_accel).size());
}

TEST(BusFaults, TheFramesOfSkippedTicksAreLostNotSentLate) {
  // A loop that overran skips ticks 105..109: the flood's frames due in them never go out, so the
  // bus does not get a burst of five at tick 110 (what a late catch-up would send).
  auto session = session_with("[[fault]]\nkind = \"flood\"\nrate = 1000\nstart = 0.1\nend = 0.12\n");
  std::vector<std::uint64_t> ticks;
  for (std::uint64_t tick = 0; tick < 130; ++tick) {
    if (tick >= 105 && tick < 110) continue;
    for (const can::TimedFrame& frame : session->tick(tick, driver_frames(tick))) {
      if (frame.frame.id == 0x7FF) ticks.push_back(tick);
    }
  }
  std::vector<std::uint64_t> expected;
  for (std::uint64_t tick = 100; tick < 120; ++tick) {
    if (tick < 105 || tick >= 110) expected.push_back(tick);
  }
  EXPECT_EQ(ticks, expected);
}

TEST(ReceiveFaults, IgnoreInputDropsTheFramesBeforeTheMonitorSoItsTimeoutActs) {
  // DRIVER_STEERING (timeout 100 ms) ignored from 0.1 s to 0.4 s: timed out from tick 200 on
  // (its last frame accepted at tick 90), fresh again with the frame at tick 400.
  auto session =
      session_with("[[fault]]\nkind = \"ignore_input\"\nmessage = \"DRIVER_STEERING\"\nstart = 0.1\nend = 0.4\n");
  const std::size_t input =
      static_cast<std::size_t>(vehicle_mapping().find_input("DRIVER_STEERING") - vehicle_mapping().inputs.data());
  std::vector<std::uint64_t> timed_out;
  for (std::uint64_t tick = 0; tick < 600; ++tick) {
    session->tick(tick, driver_frames(tick));
    if (session->status().input_timed_out[input] != 0) timed_out.push_back(tick);
  }
  ASSERT_FALSE(timed_out.empty());
  EXPECT_EQ(timed_out.front(), 191U);  // 100 ms after the last accepted frame (tick 90), as a real loss
  EXPECT_EQ(timed_out.back(), 399U);
  EXPECT_EQ(session->faults().status().front().frames_affected, 30U);  // ticks 100, 110, ..., 390
}

TEST(FaultCommands, InjectActsFromTheNextTickClearEndsItBadOnesChangeNothing) {
  auto baseline_session = session_with("");
  auto session = session_with("");
  const auto base = run(*baseline_session, 100);
  run(*session, 100);
  const auto spec =
      faults::fault_from_json(R"({"name": "live", "kind": "stop", "message": "YAW_ACCEL"})", session->fault_context());
  const FaultChange injected = session->inject_fault(spec);
  ASSERT_TRUE(injected.ok()) << injected.error;
  EXPECT_EQ(injected.name, "live");
  // The same name again, and a window over: refused, nothing changes.
  EXPECT_NE(session->inject_fault(spec).error.find("active or scheduled"), std::string::npos);
  auto late = faults::fault_from_json(R"({"kind": "stop", "message": "WHEEL_SPEEDS", "end": 0.05})", context());
  EXPECT_NE(session->inject_fault(late).error.find("before it would start"), std::string::npos);
  const auto during = run(*session, 50, 100);
  EXPECT_TRUE(of_id(during, yaw_accel).empty());
  EXPECT_EQ(of_id(during, wheel_speeds).size(), 5U);
  EXPECT_FALSE(session->clear_fault("nonesuch").ok());
  ASSERT_TRUE(session->clear_fault("live").ok());
  const auto after = run(*session, 50, 150);
  EXPECT_EQ(ticks_of(of_id(after, yaw_accel)), (std::vector<std::uint64_t>{151, 161, 171, 181, 191}));
  const auto status = session->faults().status();
  ASSERT_EQ(status.size(), 1U);
  EXPECT_EQ(status[0].start, 100U);
  EXPECT_EQ(status[0].end, 150U);
  EXPECT_EQ(status[0].frames_affected, 5U);
  EXPECT_TRUE(status[0].cleared);
  // A live fault without a name is named by the session; beyond max_faults, refused.
  for (std::size_t index = 0; index < faults::max_faults; ++index) {
    const FaultChange change = session->inject_fault(
        faults::fault_from_json(R"({"kind": "offset", "signal": "YAW_ACCEL.YawRate", "value": 0})", context()));
    ASSERT_TRUE(change.ok()) << index << ": " << change.error;
  }
  EXPECT_NE(session->inject_fault(spec).error.find("the most a run holds"), std::string::npos);
  EXPECT_EQ(session->clear_all_faults(), faults::max_faults);
  EXPECT_TRUE(session->inject_fault(spec).ok()) << "cleared faults make room";
}

// A soak run that injects and clears faults for days: the finished ones are listed up to
// max_listed_finished_faults, the latest, and the earlier ones counted with their frames, so that
// memory and a status answer stay bounded (4000 faults made one answer 546 KB, past what a client
// that pipelines reads may leave unread).
TEST(FaultCommands, FinishedFaultsAreListedUpToTheLimitAndCountedBeyondIt) {
  auto session = session_with("");
  run(*session, 10);
  const std::size_t injected = faults::max_listed_finished_faults + 3 * faults::max_faults;
  std::uint64_t tick = 10;
  for (std::size_t index = 0; index < injected; ++index) {
    const FaultChange change = session->inject_fault(faults::fault_from_json(
        R"({"name": "f)" + std::to_string(index) + R"(", "kind": "stop", "message": "YAW_ACCEL"})", context()));
    ASSERT_TRUE(change.ok()) << change.error;
    run(*session, 10, tick);
    tick += 10;
    ASSERT_TRUE(session->clear_fault("f" + std::to_string(index)).ok());
    run(*session, 1, tick);
    tick += 1;
  }
  // Finished faults leave the active list when it is full (max_faults), so up to that many more are listed.
  const auto status = session->faults().status();
  const faults::UnlistedFaults& unlisted = session->faults().unlisted();
  EXPECT_LE(status.size(), faults::max_listed_finished_faults + faults::max_faults);
  EXPECT_GT(unlisted.count, 0U);
  EXPECT_EQ(status.size() + unlisted.count, injected) << "each fault listed or counted";
  EXPECT_EQ(status.front().name, "f" + std::to_string(unlisted.count)) << "the latest are listed, in order";
  EXPECT_EQ(status.back().name, "f" + std::to_string(injected - 1));
  EXPECT_EQ(unlisted.frames_affected, unlisted.count) << "one YAW_ACCEL frame per 10 ticks stopped";
}

TEST(FaultJson, ErrorsNameTheKeyAndTheClosestName) {
  const auto error_of = [](const std::string& json) {
    try {
      faults::fault_from_json(json, context());
    } catch (const faults::FaultError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of(R"({"kind": "offset", "signal": "YAW_ACCEL.YawRat", "value": 1})"),
            "fault.signal: error: no signal 'YawRat' in YAW_ACCEL (did you mean 'YawRate'?)");
  EXPECT_NE(error_of(R"({"kind": "drop", "message": "YAW_ACCEL", "probability": 1.5})")
                .find("fault.probability: error: 'probability' = 1.5 is outside [0, 1]"),
            std::string::npos);
  EXPECT_NE(error_of("[1]").find("a JSON object"), std::string::npos);
  EXPECT_NE(error_of("{").find("not JSON"), std::string::npos);
  EXPECT_NE(error_of(R"({"kind": "stop", "message": ["YAW_ACCEL"]})").find("fault.message: error"), std::string::npos);
}

std::string schedule_error(const std::string& text) {
  try {
    schedule_of(text);
  } catch (const faults::FaultError& error) {
    return error.what();
  }
  return "no error";
}

TEST(FaultSchedule, BadInputsGiveLocatedErrorsWithTheClosestNames) {
  const std::map<std::string, std::string> cases = {
      {"[[fault]]\nkind = \"ofset\"\nsignal = \"YAW_ACCEL.YawRate\"\nvalue = 1\n",
       "faults.toml:2:8: error: fault 'fault-1': unknown kind 'ofset' (did you mean 'offset'?)"},
      {"[[fault]]\nkind = \"offset\"\nsignal = \"YAW_ACEL.YawRate\"\nvalue = 1\n",
       "faults.toml:3:10: error: fault 'fault-1': no output message 'YAW_ACEL' (did you mean 'YAW_ACCEL'?)"},
      {"[[fault]]\nkind = \"offset\"\nsignal = \"YAW_ACCEL.YawRat\"\nvalue = 1\n",
       "faults.toml:3:10: error: fault 'fault-1': no signal 'YawRat' in YAW_ACCEL (did you mean 'YawRate'?)"},
      {"[[fault]]\nkind = \"offset\"\nsignal = \"YAW_ACCEL.YawRate\"\nvalu = 1\nvalue = 1\n",
       "faults.toml:4:8: error: fault 'fault-1': unknown key 'valu' for kind offset (did you mean 'value'?"},
      {"[[fault]]\nkind = \"offset\"\nsignal = \"DRIVER_STEERING.DriverTorque\"\nvalue = 1\n",
       "faults.toml:3:10: error: fault 'fault-1': DRIVER_STEERING is a message hilemu receives, not one it sends"},
      {"[[fault]]\nkind = \"stop\"\nmessage = \"YAW_ACCEL\"\nstart = 2\nend = 1\n",
       "faults.toml:5:7: error: fault 'fault-1': 'end' (1 s, tick 1000) is not after 'start' (tick 2000)"},
      {"[[fault]]\nkind = \"flood\"\nrate = 0\n",
       "faults.toml:3:8: error: fault 'fault-1': 'rate' = 0 is outside (0, 100000] frames per second"},
      {"[[fault]]\nkind = \"drop\"\nmessage = \"YAW_ACCEL\"\nprobability = -0.1\n",
       "faults.toml:4:15: error: fault 'fault-1': 'probability' = -0.1 is outside [0, 1]"},
      {"[[fault]]\nkind = \"ignore_input\"\nmessage = \"ESC_BRAKE_REQEST\"\n",
       "faults.toml:3:11: error: fault 'fault-1': no input message 'ESC_BRAKE_REQEST' (did you mean "
       "'ESC_BRAKE_REQUEST'?)"},
      {"[[fault]]\nkind = \"flood\"\nrate = 10\nid = \"0x210\"\n",
       "faults.toml:4:6: error: fault 'fault-1': 'id' = 0x210 is YAW_ACCEL in the DBC"},
      {"[[fault]]\nkind = \"corrupt_crc\"\nmessage = \"GROUND_TRUTH_POSITION\"\n",
       "faults.toml:3:11: error: fault 'fault-1': GROUND_TRUTH_POSITION has no CRC in the mapping"},
      {"[[fault]]\nkind = \"wrong_length\"\nmessage = \"YAW_ACCEL\"\nlength = 8\n",
       "faults.toml:4:10: error: fault 'fault-1': 'length' = 8 is YAW_ACCEL's own length"},
      {"[[fault]]\nname = \"a\"\nkind = \"stop\"\nmessage = \"YAW_ACCEL\"\n[[fault]]\nname = \"a\"\nkind = \"stop\"\n"
       "message = \"WHEEL_SPEEDS\"\n",
       "faults.toml:5:1: error: fault 'a': the name is already used by the fault at faults.toml:1:1"},
      {"sed = 1\n", "faults.toml:1:7: error: unknown key 'sed' (keys: seed, fault) (did you mean 'seed'?)"},
      {"[[fault]]\nkind = \"stop\"\nmessage = \"YAW_ACCEL\"\nstart = 1\nend = 2\nduration = 1\n",
       "faults.toml:6:12: error: fault 'fault-1': give 'end' or 'duration', not both"},
      {"[[fault]]\nkind = \"stuck\"\nsignal = \"VEHICLE_SPEED.DrivingDirection\"\nvalue = 1\n",
       "faults.toml:3:10: error: fault 'fault-1': VEHICLE_SPEED.DrivingDirection carries value names"},
      {"[[fault]]\nkind = \n", "faults.toml:2:8: error:"},
  };
  for (const auto& [text, expected] : cases) {
    const std::string error = schedule_error(text);
    EXPECT_NE(error.find(expected), std::string::npos) << "schedule:\n" << text << "\ngave:\n" << error;
  }
  // One fault more than a run holds: named at that fault (it was the file's 1:1).
  std::string many;
  for (std::size_t index = 0; index <= faults::max_faults; ++index) {
    many += "[[fault]]\nkind = \"stop\"\nmessage = \"YAW_ACCEL\"\n";
  }
  EXPECT_NE(schedule_error(many).find("faults.toml:" + std::to_string(3 * faults::max_faults + 1) +
                                      ":1: error: " + std::to_string(faults::max_faults + 1) +
                                      " faults; a run holds at most " + std::to_string(faults::max_faults)),
            std::string::npos)
      << schedule_error(many);
}

TEST(FaultSchedule, TwentyActiveFaultsAllocateNothingPerTick) {
  const std::string schedule = read_text(std::string(HILEMU_SOURCE_DIR) + "/tests/hilemu/data/every_fault_kind.toml");
  auto session = session_with(schedule);
  ASSERT_EQ(session->faults().status().size(), 20U);
  std::vector<std::vector<can::TimedFrame>> received(3000);
  for (std::uint64_t tick = 0; tick < received.size(); ++tick) received[tick] = driver_frames(tick);
  for (std::uint64_t tick = 0; tick < 10; ++tick) session->tick(tick, received[tick]);
  std::size_t allocations = 0;
  std::size_t sent = 0;
  {
    test_support::AllocationCounter counter;
    for (std::uint64_t tick = 10; tick < received.size(); ++tick) sent += session->tick(tick, received[tick]).size();
    allocations = counter.allocations();
  }
  EXPECT_EQ(allocations, 0U);
  EXPECT_GT(sent, 3000U);
  for (const faults::FaultStatus& status : session->faults().status()) {
    EXPECT_GT(status.frames_affected, 0U) << status.name << " acted";
  }
}

}  // namespace
}  // namespace hilemu::hil
