// BackgroundTask (label unit): the work runs on another thread, wait() returns only once it is done
// (what the session relies on to read the series afterwards) and hands back what it threw.

#include "hil/background_task.hpp"

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

namespace hilemu::hil {
namespace {

TEST(BackgroundTask, TheWorkRunsOnAnotherThreadAndWaitReturnsOnlyWhenItIsDone) {
  BackgroundTask task;
  for (int round = 0; round < 3; ++round) {  // the same thread takes work after work
    std::atomic<bool> done = false;
    std::thread::id ran_on;
    task.start([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      ran_on = std::this_thread::get_id();
      done = true;
    });
    EXPECT_TRUE(task.busy());
    task.wait();
    EXPECT_TRUE(done) << "wait() returned before the work was done, round " << round;
    EXPECT_NE(ran_on, std::this_thread::get_id());
    EXPECT_FALSE(task.busy());
  }
  task.wait();  // idle: returns at once
}

TEST(BackgroundTask, WaitRethrowsWhatTheWorkThrewAndTheTaskTakesMoreWork) {
  BackgroundTask task;
  task.start([] { throw std::runtime_error("analysis failed"); });
  EXPECT_THROW(task.wait(), std::runtime_error);
  int value = 0;
  task.start([&] { value = 7; });
  task.wait();
  EXPECT_EQ(value, 7);
}

TEST(BackgroundTask, DestroyedBusyItWaitsForTheWorkFirst) {
  std::atomic<bool> done = false;
  {
    BackgroundTask task;
    task.start([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      done = true;
    });
  }
  EXPECT_TRUE(done);
}

}  // namespace
}  // namespace hilemu::hil
