// Without privileges, every tuning step must degrade to a warning that tells the user what did not
// happen and how to fix it; with them, it must really change the thread. The tests run as root
// here, so the failing paths are exercised by injecting the failing system call (SystemCalls) or by
// asking for something invalid.

#include "realtime/tuning.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pthread.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace hilemu::realtime {
namespace {

using testing::HasSubstr;

int fails_with_eperm_lock(int) { return EPERM; }
int fails_with_enomem_lock(int) { return ENOMEM; }
int fails_with_eperm_scheduler(int, int) { return EPERM; }
int fails_with_eperm_affinity(const cpu_set_t&) { return EPERM; }
int fails_with_eacces_open(const char*, int&) { return EACCES; }
int fails_with_einval_slack(unsigned long) { return EINVAL; }

int last_flags = 0;
int records_lock(int flags) {
  last_flags = flags;
  return 0;
}
int last_policy = -1;
int last_priority = -1;
int scheduler_calls = 0;
int records_scheduler(int policy, int priority) {
  ++scheduler_calls;
  last_policy = policy;
  last_priority = priority;
  return 0;
}

SystemCalls all_failing() {
  return {fails_with_eperm_lock, fails_with_eperm_scheduler, fails_with_eperm_affinity, fails_with_eacces_open,
          fails_with_einval_slack};
}

TEST(Tuning, MemoryLockWithoutPermissionExplainsCapIpcLock) {
  const TuningResult result = lock_memory(all_failing());
  EXPECT_FALSE(result.applied);
  EXPECT_THAT(result.message, HasSubstr("memory not locked"));
  EXPECT_THAT(result.message, HasSubstr("Operation not permitted"));
  EXPECT_THAT(result.message, HasSubstr("CAP_IPC_LOCK"));
}

TEST(Tuning, MemoryLockOverTheLimitExplainsUlimit) {
  SystemCalls calls = all_failing();
  calls.lock_all_memory = fails_with_enomem_lock;
  const TuningResult result = lock_memory(calls);
  EXPECT_FALSE(result.applied);
  EXPECT_THAT(result.message, HasSubstr("memlock limit"));
  EXPECT_THAT(result.message, HasSubstr("ulimit -l"));
}

TEST(Tuning, MemoryLockLocksCurrentAndFuturePages) {
  SystemCalls calls = all_failing();
  calls.lock_all_memory = records_lock;
  const TuningResult result = lock_memory(calls);
  EXPECT_TRUE(result.applied);
  EXPECT_EQ(last_flags, MCL_CURRENT | MCL_FUTURE);
}

TEST(Tuning, FifoWithoutPermissionWarnsAndExplainsCapSysNice) {
  const TuningResult result = set_fifo_priority(80, all_failing());
  EXPECT_FALSE(result.applied);
  EXPECT_THAT(result.message, HasSubstr("SCHED_FIFO priority 80 not set"));
  EXPECT_THAT(result.message, HasSubstr("Operation not permitted"));
  EXPECT_THAT(result.message, HasSubstr("SCHED_OTHER"));
  EXPECT_THAT(result.message, HasSubstr("CAP_SYS_NICE"));
  EXPECT_THAT(result.message, HasSubstr("ulimit -r 80"));
}

TEST(Tuning, InvalidFifoPriorityIsRejectedBeforeAnySystemCall) {
  SystemCalls calls = all_failing();
  calls.set_thread_scheduler = records_scheduler;
  scheduler_calls = 0;
  for (const int priority : {0, 100, -3}) {
    const TuningResult result = set_fifo_priority(priority, calls);
    EXPECT_FALSE(result.applied);
    EXPECT_THAT(result.message, HasSubstr("priority must be 1..99"));
  }
  EXPECT_EQ(scheduler_calls, 0);
}

TEST(Tuning, FifoAsksForSchedFifoAtThePriority) {
  SystemCalls calls = all_failing();
  calls.set_thread_scheduler = records_scheduler;
  const TuningResult result = set_fifo_priority(70, calls);
  EXPECT_TRUE(result.applied) << result.message;
  EXPECT_EQ(last_policy, SCHED_FIFO);
  EXPECT_EQ(last_priority, 70);
}

TEST(Tuning, FifoReallyChangesTheCallingThreadWhenPermitted) {
  TuningResult result;
  int policy = -1;
  sched_param parameters{};
  std::thread worker([&] {
    result = set_fifo_priority(10);
    pthread_getschedparam(pthread_self(), &policy, &parameters);
  });
  worker.join();
  if (!result.applied) {
    GTEST_SKIP() << "no permission for SCHED_FIFO here: " << result.message;
  }
  EXPECT_EQ(policy, SCHED_FIFO);
  EXPECT_EQ(parameters.sched_priority, 10);
}

TEST(Tuning, AffinityToACpuThatDoesNotExistWarns) {
  TuningResult result;
  std::thread worker([&] { result = set_cpu_affinity(std::vector<int>{1000}); });  // real call: EINVAL
  worker.join();
  EXPECT_FALSE(result.applied);
  EXPECT_THAT(result.message, HasSubstr("CPU affinity {1000} not set"));
  EXPECT_THAT(result.message, HasSubstr("Invalid argument"));
  EXPECT_THAT(result.message, HasSubstr("this machine has CPUs 0.."));
}

TEST(Tuning, AffinityOutOfRangeIsRejected) {
  const TuningResult result = set_cpu_affinity(std::vector<int>{-1}, all_failing());
  EXPECT_FALSE(result.applied);
  EXPECT_THAT(result.message, HasSubstr("CPU -1 is out of range"));
}

TEST(Tuning, AffinityWithoutPermissionWarns) {
  const TuningResult result = set_cpu_affinity(std::vector<int>{0, 1}, all_failing());
  EXPECT_FALSE(result.applied);
  EXPECT_THAT(result.message, HasSubstr("CPU affinity {0,1} not set: Operation not permitted"));
}

TEST(Tuning, AffinityReallyPinsTheCallingThread) {
  TuningResult result;
  cpu_set_t set;
  CPU_ZERO(&set);
  std::thread worker([&] {
    result = set_cpu_affinity(std::vector<int>{0});
    pthread_getaffinity_np(pthread_self(), sizeof set, &set);
  });
  worker.join();
  ASSERT_TRUE(result.applied) << result.message;
  EXPECT_EQ(CPU_COUNT(&set), 1);
  EXPECT_TRUE(CPU_ISSET(0, &set));
}

TEST(Tuning, TimerSlackReallyChangesTheCallingThread) {
  TuningResult result;
  long slack = -1;
  std::thread worker([&] {
    result = set_timer_slack(1);
    slack = prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0);
  });
  worker.join();
  EXPECT_TRUE(result.applied) << result.message;
  EXPECT_EQ(slack, 1);
}

TEST(Tuning, ZeroTimerSlackIsRefusedBecauseItMeansTheDefault) {
  const TuningResult result = set_timer_slack(0, all_failing());
  EXPECT_FALSE(result.applied);
  EXPECT_THAT(result.message, HasSubstr("use 1 ns"));
}

TEST(Tuning, CpuLatencyRequestWritesTheBinaryValueAndHoldsTheFile) {
  const std::string path = testing::TempDir() + "hilemu_cpu_latency_test";
  std::ofstream(path).close();
  CpuLatencyRequest request;
  const TuningResult result = CpuLatencyRequest::hold(7, request, path.c_str());
  EXPECT_TRUE(result.applied) << result.message;
  EXPECT_TRUE(request.active());
  std::ifstream file(path, std::ios::binary);
  std::int32_t value = -1;
  file.read(reinterpret_cast<char*>(&value), sizeof value);
  EXPECT_EQ(value, 7);
  std::remove(path.c_str());
}

TEST(Tuning, CpuLatencyRequestWithoutTheDeviceWarns) {
  CpuLatencyRequest request;
  const TuningResult result = CpuLatencyRequest::hold(0, request, "/nonexistent/cpu_dma_latency");
  EXPECT_FALSE(result.applied);
  EXPECT_FALSE(request.active());
  EXPECT_THAT(result.message, HasSubstr("No such file or directory"));
  EXPECT_THAT(result.message, HasSubstr("deep sleep states"));
}

TEST(Tuning, ApplyReportsEveryRequestedStepInOrder) {
  TuningOptions options;
  options.lock_memory = true;
  options.fifo_priority = 80;
  options.cpus = {1};
  options.cpu_latency_us = 0;
  options.timer_slack_ns = 1;
  const TuningReport report = apply_tuning(options, all_failing());
  ASSERT_EQ(report.results.size(), 5u);
  EXPECT_FALSE(report.all_applied());
  EXPECT_THAT(report.results[0].message, HasSubstr("memory not locked"));
  EXPECT_THAT(report.results[1].message, HasSubstr("CPU affinity"));
  EXPECT_THAT(report.results[2].message, HasSubstr("SCHED_FIFO"));
  EXPECT_THAT(report.results[3].message, HasSubstr("timer slack not set: Invalid argument"));
  EXPECT_THAT(report.results[4].message, HasSubstr("Permission denied"));
  EXPECT_THAT(report.results[4].message, HasSubstr("run as root"));
}

TEST(Tuning, ApplyWithNothingRequestedDoesNothing) {
  const TuningReport report = apply_tuning(TuningOptions{}, all_failing());
  EXPECT_TRUE(report.results.empty());
  EXPECT_TRUE(report.all_applied());
}

}  // namespace
}  // namespace hilemu::realtime
