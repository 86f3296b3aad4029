// Ctrl-C and SIGTERM must end `hilemu run` cleanly (finish the tick, print the summary), a second
// Ctrl-C must still kill a stuck program, and the handlers must not outlive their owner.

#include "realtime/stop_flag.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <stdexcept>

#include "realtime/clock.hpp"
#include "realtime/fixed_step_loop.hpp"

namespace hilemu::realtime {
namespace {

extern "C" void previous_test_handler(int) {}

TEST(StopOnSignals, SignalSetsTheFlag) {
  StopFlag flag;
  StopOnSignals signals(flag);
  EXPECT_FALSE(flag.requested());
  std::raise(SIGTERM);
  EXPECT_TRUE(flag.requested());
}

TEST(StopOnSignals, SignalDuringATickStopsTheLoopAfterThatTick) {
  VirtualClock clock;
  FixedStepLoop loop(clock, LoopConfig{});
  StopOnSignals signals(loop.stop_flag());
  const LoopResult result = loop.run([](const Tick& tick) {
    if (tick.index == 5) {
      std::raise(SIGINT);
    }
  });
  EXPECT_EQ(result.reason, StopReason::stop_requested);
  EXPECT_EQ(result.ticks_run, 6u);
}

TEST(StopOnSignals, RestoresThePreviousHandlersWhenDestroyed) {
  struct sigaction mine {
  }, saved{}, now{};
  mine.sa_handler = previous_test_handler;
  sigemptyset(&mine.sa_mask);
  ASSERT_EQ(sigaction(SIGINT, &mine, &saved), 0);
  {
    StopFlag flag;
    StopOnSignals signals(flag);
    sigaction(SIGINT, nullptr, &now);
    EXPECT_NE(now.sa_handler, &previous_test_handler);
  }
  sigaction(SIGINT, nullptr, &now);
  EXPECT_EQ(now.sa_handler, &previous_test_handler);
  sigaction(SIGINT, &saved, nullptr);
}

TEST(StopOnSignals, OnlyOneInstanceMayOwnTheSignals) {
  StopFlag first_flag;
  StopFlag second_flag;
  StopOnSignals first(first_flag);
  EXPECT_THROW(StopOnSignals second(second_flag), std::logic_error);
}

TEST(StopOnSignalsDeathTest, SecondSignalKillsAProgramThatDidNotStop) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        StopFlag flag;
        StopOnSignals signals(flag);
        std::raise(SIGINT);  // clean stop requested ... but the program never stops
        std::raise(SIGINT);
        std::exit(0);
      },
      testing::KilledBySignal(SIGINT), "");
}

}  // namespace
}  // namespace hilemu::realtime
