// Lock-step (`hilemu run --lock-step`, hil/live/lock_step_gate.hpp) with an in-process ECU that is
// slower than the step: it answers each YAW_ACCEL frame (every 10 ms, phase 1 ms) with a steering
// command and a brake request computed from the yaw rate it read — a closed loop — but only a few
// milliseconds of wall time later. On the monotonic clock that answer would land in whichever tick
// the wall clock reached; in lock-step it lands in the tick right after the trigger, every time,
// so two runs are byte-identical and a recording replays with --check to zero differences.

#include <chrono>
#include <cmath>
#include <deque>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "tests/hilemu/core_support.hpp"
#include "tests/hilemu/replay_support.hpp"
#include "hil/live/live_runner.hpp"
#include "hil/live/run_summary.hpp"
#include "hil/replay/recording.hpp"

namespace hilemu::hil {
namespace {

using namespace testing;
using Clock = std::chrono::steady_clock;

constexpr std::uint32_t yaw_accel_id = 0x210;

class SlowEcu final : public BusPort {
 public:
  explicit SlowEcu(std::chrono::microseconds delay, std::uint64_t answers = ~std::uint64_t{0})
      : delay_(delay), answers_left_(answers) {
    if (answers > 0) answer(0.0);  // a lock-step ECU announces itself when it starts
  }

  std::size_t receive(std::span<can::TimedFrame> frames) noexcept override {
    std::size_t count = 0;
    const auto now = Clock::now();
    while (count < frames.size() && !pending_.empty() && pending_.front().first <= now) {
      frames[count++] = {pending_.front().second, {}};
      pending_.pop_front();
    }
    return count;
  }
  can_io::SendStatus send(const Frame& frame) noexcept override {
    if (frame.id != yaw_accel_id || answers_left_ == 0) return can_io::SendStatus::sent;
    --answers_left_;
    answer(decoded(frame, "YAW_ACCEL", "YawRate"));
    return can_io::SendStatus::sent;
  }
  bool poll_event(can_io::BusEvent&) noexcept override { return false; }

 private:
  void answer(double yaw_rate) {  // deg/s
    const auto due = Clock::now() + delay_;
    const double steering = 30.0 * std::sin(0.05 * static_cast<double>(answered_));
    pending_.emplace_back(due, input_frame("DRIVER_STEERING", {{"SteeringWheelAngleCommand", steering}}, answered_));
    const double pressure = std::min(80.0, 4.0 * std::fabs(yaw_rate));
    pending_.emplace_back(
        due, input_frame("ESC_BRAKE_REQUEST", {{"BrakeRequestActive", 1.0}, {"BrakePressureRequestFL", pressure}},
                         answered_));
    ++answered_;
  }

  std::chrono::microseconds delay_;
  std::uint64_t answers_left_;
  std::uint64_t answered_ = 0;
  std::deque<std::pair<Clock::time_point, Frame>> pending_;
};

// Every tick's received and sent frames, as (tick, id, bytes).
class Trace final : public TickObserver {
 public:
  using Entry = std::tuple<std::uint64_t, std::uint32_t, std::vector<std::uint8_t>>;
  void on_tick(std::uint64_t tick, std::span<const can::TimedFrame> received,
               std::span<const can::TimedFrame> frames_sent, const TimingFigures*) noexcept override {
    received_ticks.insert(received_ticks.end(), received.size(), tick);
    for (const can::TimedFrame& frame : frames_sent) {
      sent.emplace_back(
          tick, frame.frame.id,
          std::vector<std::uint8_t>(frame.frame.data.begin(), frame.frame.data.begin() + frame.frame.length));
    }
  }
  void on_finish(std::uint64_t, std::span<const can::TimedFrame>) noexcept override {}
  std::vector<std::uint64_t> received_ticks;
  std::vector<Entry> sent;
};

struct LockStepRun {
  LiveResult result;
  Trace trace;
};

LockStepRun run_lock_step(std::chrono::microseconds ecu_delay, std::uint64_t ticks,
                          std::chrono::milliseconds timeout = std::chrono::milliseconds(1000),
                          std::uint64_t answers = ~std::uint64_t{0}) {
  auto session = make_session(60.0 / 3.6);
  LiveOptions options;
  options.tick_limit = ticks;
  options.lock_step_timeout = timeout;
  LockStepRun run;
  LiveRunner runner(*session, options, nullptr, &run.trace);
  SlowEcu ecu(ecu_delay, answers);
  run.result = runner.run(ecu);
  return run;
}

TEST(LockStep, ASlowEcusAnswersLandOnTheGridOfItsFirstFrameEveryTime) {
  // 3 ms of wall time per answer against a 1 ms step: in real time an answer would land 3 to 4
  // ticks after its trigger, by chance. In lock-step the ECU's announcement is applied in tick 0
  // (the loop waited for it before starting), which sets the 10 ms grid of both its messages: the
  // answer to YAW_ACCEL of tick 10k + 1 is waited for and applied in tick 10(k + 1).
  const LockStepRun run = run_lock_step(std::chrono::microseconds(3000), 300);
  ASSERT_TRUE(run.result.lock_step.has_value());
  EXPECT_EQ(run.result.lock_step->timeouts, 0U);
  EXPECT_GE(run.result.lock_step->waits, 29U) << "one wait per answer";
  ASSERT_EQ(run.trace.received_ticks.size(), 2U * 30U) << "the announcement and the answers, two frames each";
  for (std::size_t frame = 0; frame < run.trace.received_ticks.size(); ++frame) {
    EXPECT_EQ(run.trace.received_ticks[frame], 10U * (frame / 2)) << "frame " << frame;
  }
  // Lock-step has no wall-clock figures: the loop's statistics are those of a virtual clock.
  EXPECT_EQ(run.result.timing.overruns, 0U);
  EXPECT_EQ(run.result.timing.wake_latency.max, 0);
}

TEST(LockStep, AFastEcusEarlyAnswerIsHeldBackToItsGrid) {
  // 100 us: the answer to tick 1's YAW_ACCEL arrives while the loop races through ticks 2..9; it
  // is still applied in tick 10, as the slow ECU's is (determinism does not depend on speed).
  const LockStepRun run = run_lock_step(std::chrono::microseconds(100), 300);
  ASSERT_EQ(run.trace.received_ticks.size(), 2U * 30U);
  for (std::size_t frame = 0; frame < run.trace.received_ticks.size(); ++frame) {
    EXPECT_EQ(run.trace.received_ticks[frame], 10U * (frame / 2)) << "frame " << frame;
  }
}

TEST(LockStep, TwoRunsWithTheSameEcuSendTheSameBytesInTheSameTicks) {
  // The ECU's answer depends on the yaw rate it read (closed loop), and its delay differs between
  // the runs: the emulator's output must not.
  const LockStepRun first = run_lock_step(std::chrono::microseconds(500), 400);
  const LockStepRun second = run_lock_step(std::chrono::microseconds(2500), 400);
  EXPECT_EQ(first.trace.received_ticks, second.trace.received_ticks);
  ASSERT_EQ(first.trace.sent.size(), second.trace.sent.size());
  EXPECT_TRUE(first.trace.sent == second.trace.sent);
}

TEST(LockStep, AnEcuThatFallsSilentCostsOneTimeoutPerDueTickAndTheRunGoesOn) {
  // The announcement (tick 0) and 5 answers (ticks 10, ..., 50), then silence: both messages are
  // due again at tick 60 and at every tick after it; each of ticks 60..79 waits 20 ms, times out
  // and runs without them.
  const LockStepRun run = run_lock_step(std::chrono::microseconds(200), 80, std::chrono::milliseconds(20), 5);
  ASSERT_TRUE(run.result.lock_step.has_value());
  EXPECT_EQ(run.result.loop.ticks_run, 80U);
  EXPECT_EQ(run.result.lock_step->timeouts, 80U - 60U);
}

TEST(LockStep, WithoutAnEcuTheFirstWaitTimesOutAndTheRestRunFreely) {
  const LockStepRun run = run_lock_step(std::chrono::microseconds(0), 200, std::chrono::milliseconds(20), 0);
  ASSERT_TRUE(run.result.lock_step.has_value());
  EXPECT_EQ(run.result.lock_step->timeouts, 1U) << "tick 0 waited for the ECU's first frame";
  EXPECT_EQ(run.result.loop.ticks_run, 200U);
}

// A peer that sends its cyclic message far faster than its cycle: every frame ahead of its tick is held
// in the stage, which holds receive_capacity frames; the rest must be counted, not vanish.
class FloodingEcu final : public BusPort {
 public:
  std::size_t receive(std::span<can::TimedFrame> frames) noexcept override {
    std::size_t count = 0;
    for (; count < frames.size() && count < 3; ++count) {
      frames[count] = {input_frame("ESC_BRAKE_REQUEST", {{"BrakeRequestActive", 0.0}}, counter_++), {}};
    }
    return count;
  }
  can_io::SendStatus send(const Frame&) noexcept override { return can_io::SendStatus::sent; }
  bool poll_event(can_io::BusEvent&) noexcept override { return false; }

 private:
  std::uint64_t counter_ = 0;
};

TEST(LockStep, FramesDroppedBecauseTheStageIsFullAreCounted) {
  auto session = make_session(60.0 / 3.6);
  LiveOptions options;
  options.tick_limit = 50;
  options.lock_step_timeout = std::chrono::milliseconds(100);
  options.receive_capacity = 8;
  LiveRunner runner(*session, options, nullptr);
  FloodingEcu ecu;
  const LiveResult result = runner.run(ecu);
  ASSERT_TRUE(result.lock_step);
  // 3 frames per drain, one applied per 10 ticks: the stage of 8 fills within the first ticks.
  EXPECT_GT(result.lock_step->dropped_frames, 50U);
  EXPECT_NE(run_summary(*session, result).render_text().find("frames dropped"), std::string::npos);
}

TEST(LockStep, ARecordedLockStepRunReplaysToZeroDifferences) {
  ScratchDirectory directory("lock-step-record");
  SetupOptions options;
  options.speed_kmh = 60.0;
  const hil::Setup setup = load_setup(options);
  auto session = setup.make_session();
  RecorderOptions record;
  record.directory = directory.path() / "run";
  record.step = session->step();
  Recorder recorder(record, make_recording_config(setup, {"vcan0"}));
  LiveOptions live;
  live.tick_limit = 500;
  live.timing_window = std::chrono::milliseconds(100);
  live.lock_step_timeout = std::chrono::milliseconds(1000);
  LiveRunner runner(*session, live, nullptr, &recorder);
  SlowEcu ecu(std::chrono::microseconds(1500));
  const LiveResult result = runner.run(ecu);
  const RecorderStatistics recorded = recorder.stop("duration");
  EXPECT_EQ(recorded.ticks, 500U);
  EXPECT_GE(result.frames_received, 2U * 50U);

  const OutputComparison comparison = check_recording(directory.path() / "run");
  EXPECT_TRUE(comparison.identical()) << comparison.differing << " differing, " << comparison.missing << " missing, "
                                      << comparison.extra << " extra";
  EXPECT_GT(comparison.compared, 300U) << "every frame of the 500 ticks";
}

}  // namespace
}  // namespace hilemu::hil
