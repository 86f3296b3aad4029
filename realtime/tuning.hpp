#pragma once
// Optional real-time tuning for the loop thread: lock memory (no page faults mid-tick), SCHED_FIFO
// priority (preempts ordinary tasks), CPU affinity (pin to an isolated core), a PM QoS request on
// /dev/cpu_dma_latency (keeps cores out of deep idle states whose exit latency adds to wake-ups),
// and the thread's timer slack (Linux lets the timers of a SCHED_OTHER thread fire up to 50 us late
// by default, to batch wake-ups; SCHED_FIFO threads have none; setting it needs no privilege).
//
// Each step degrades instead of failing: without the privilege it needs, it returns applied = false
// and a message that says what did not happen, why (the errno text), what it costs, and how to
// grant it. The application logs the messages (spdlog); this layer prints nothing.
//
// Scheduling and affinity apply to the calling thread (call from the loop thread), mlockall to the
// whole process. The system calls are reached through SystemCalls so tests can inject failures.

#include <sched.h>

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace hilemu::realtime {

struct TuningResult {
  bool applied = false;
  std::string message;  // what was done, or the warning
};

// Each returns 0 or an errno value.
struct SystemCalls {
  int (*lock_all_memory)(int flags);
  int (*set_thread_scheduler)(int policy, int priority);
  int (*set_thread_affinity)(const cpu_set_t& cpus);
  int (*open_write_only)(const char* path, int& descriptor);
  int (*set_timer_slack)(unsigned long nanoseconds);

  static SystemCalls real() noexcept;
};

TuningResult lock_memory(const SystemCalls& calls = SystemCalls::real());
TuningResult set_fifo_priority(int priority, const SystemCalls& calls = SystemCalls::real());
TuningResult set_cpu_affinity(std::span<const int> cpus, const SystemCalls& calls = SystemCalls::real());
TuningResult set_timer_slack(unsigned long nanoseconds, const SystemCalls& calls = SystemCalls::real());

// Holds a PM QoS CPU latency request while alive (the kernel drops it when the file is closed).
class CpuLatencyRequest {
 public:
  CpuLatencyRequest() = default;
  ~CpuLatencyRequest();
  CpuLatencyRequest(CpuLatencyRequest&& other) noexcept;
  CpuLatencyRequest& operator=(CpuLatencyRequest&& other) noexcept;
  CpuLatencyRequest(const CpuLatencyRequest&) = delete;
  CpuLatencyRequest& operator=(const CpuLatencyRequest&) = delete;

  bool active() const noexcept { return descriptor_ >= 0; }

  static constexpr const char* default_path = "/dev/cpu_dma_latency";
  // Writes the microseconds as the 32-bit binary value the kernel expects.
  static TuningResult hold(int microseconds, CpuLatencyRequest& request, const char* path = default_path,
                           const SystemCalls& calls = SystemCalls::real());

 private:
  int descriptor_ = -1;
};

struct TuningOptions {
  bool lock_memory = false;
  std::optional<int> fifo_priority;             // 1..99; none = stay SCHED_OTHER
  std::vector<int> cpus;                        // empty = leave affinity alone
  std::optional<int> cpu_latency_us;            // none = no PM QoS request
  std::optional<unsigned long> timer_slack_ns;  // none = keep the inherited slack (50 us by default)
};

struct TuningReport {
  std::vector<TuningResult> results;  // one per requested step, in the order applied
  CpuLatencyRequest cpu_latency;      // keep alive for as long as the loop runs
  bool all_applied() const noexcept;
};

TuningReport apply_tuning(const TuningOptions& options, const SystemCalls& calls = SystemCalls::real());

// True on a PREEMPT_RT kernel (/sys/kernel/realtime reads 1), e.g. Debian's linux-image-rt-amd64.
bool kernel_is_preempt_rt();

}  // namespace hilemu::realtime
