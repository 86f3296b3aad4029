// The live loop without CAN (label unit): LiveRunner on the monotonic clock with a bus substitute.
// What matters here is what does not depend on a kernel: the tick path allocates nothing, every
// received frame reaches the session in order, the frames it returns reach the bus, and the loop
// hands the status frame fresh timing figures once per window.

#include <atomic>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/allocation_counter.hpp"
#include "tests/hilemu/core_support.hpp"
#include "hil/live/live_runner.hpp"

namespace hilemu::hil {
namespace {

using namespace testing;

// Frames queued before the run arrive in the first tick; sends are counted, not stored.
class FakeBus final : public BusPort {
 public:
  std::vector<can::TimedFrame> pending;
  std::size_t next = 0;
  std::uint64_t sent = 0;
  std::uint64_t sent_status = 0;

  std::size_t receive(std::span<can::TimedFrame> frames) noexcept override {
    std::size_t count = 0;
    while (count < frames.size() && next < pending.size()) frames[count++] = pending[next++];
    return count;
  }
  can_io::SendStatus send(const Frame& frame) noexcept override {
    ++sent;
    if (frame.id == 0x3F0) ++sent_status;
    return can_io::SendStatus::sent;
  }
  bool poll_event(can_io::BusEvent&) noexcept override { return false; }
};

// Counts the allocations of the loop thread between two ticks (the counter is per thread, and
// on_tick runs inside the tick, on that thread).
class AllocationProbe final : public TickObserver {
 public:
  void on_tick(std::uint64_t tick, std::span<const can::TimedFrame> received, std::span<const can::TimedFrame>,
               const TimingFigures* timing) noexcept override {
    frames_seen += received.size();
    if (timing != nullptr) ++timing_updates;
    if (!counter && !allocations && tick >= 20) counter.emplace();
    if (counter && tick >= 580) {
      allocations = counter->allocations();
      counter.reset();
    }
  }
  void on_finish(std::uint64_t, std::span<const can::TimedFrame> sent) noexcept override { final_frames = sent.size(); }

  std::optional<test_support::AllocationCounter> counter;
  std::optional<std::size_t> allocations;
  std::size_t frames_seen = 0;
  std::size_t timing_updates = 0;
  std::size_t final_frames = 0;
};

TEST(LiveRunner, TheTickPathAllocatesNothingAndEveryFrameGetsThrough) {
  auto session = make_session(50.0 / 3.6);
  FakeBus bus;
  for (std::uint64_t counter = 0; counter < 40; ++counter) {
    bus.pending.push_back({input_frame("DRIVER_STEERING", {{"SteeringWheelAngleCommand", 5.0}}, counter), {}});
  }
  LiveOptions options;
  options.tick_limit = 600;
  options.timing_window = std::chrono::milliseconds(100);
  AllocationProbe probe;
  LiveRunner runner(*session, options, nullptr, &probe);
  const LiveResult result = runner.run(bus);

  EXPECT_EQ(result.loop.reason, realtime::StopReason::tick_limit_reached);
  ASSERT_TRUE(probe.allocations.has_value());
  EXPECT_EQ(*probe.allocations, 0U) << "ticks 20..580 (timing refreshes included) allocated";
  EXPECT_EQ(probe.frames_seen, 40U);
  EXPECT_EQ(result.frames_received, 40U);
  // 40 frames with counters 0..39 in one tick: the first is taken, the other 39 advance by one.
  EXPECT_EQ(session->inputs().statistics().applied, 40U);
  EXPECT_GE(probe.timing_updates, 5U) << "one timing refresh per 100 ms window";
  EXPECT_EQ(probe.final_frames, 1U) << "the Stopping status frame";
  EXPECT_EQ(result.frames_sent, bus.sent);
  EXPECT_GE(bus.sent_status, 6U);
}

}  // namespace
}  // namespace hilemu::hil
