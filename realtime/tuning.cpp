#include "realtime/tuning.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <utility>

namespace hilemu::realtime {

namespace {

std::string error_text(int error) { return std::strerror(error); }

std::string limit_text(int resource) {
  rlimit limit{};
  if (getrlimit(resource, &limit) != 0) {
    return "unknown";
  }
  if (limit.rlim_cur == RLIM_INFINITY) {
    return "unlimited";
  }
  return std::to_string(limit.rlim_cur);
}

std::string cpu_list(std::span<const int> cpus) {
  std::string list;
  for (const int cpu : cpus) {
    if (!list.empty()) {
      list += ',';
    }
    list += std::to_string(cpu);
  }
  return list;
}

int real_lock_all_memory(int flags) { return mlockall(flags) == 0 ? 0 : errno; }

int real_set_thread_scheduler(int policy, int priority) {
  sched_param parameters{};
  parameters.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), policy, &parameters);
}

int real_set_thread_affinity(const cpu_set_t& cpus) {
  return pthread_setaffinity_np(pthread_self(), sizeof cpus, &cpus);
}

int real_open_write_only(const char* path, int& descriptor) {
  descriptor = open(path, O_WRONLY | O_CLOEXEC);
  return descriptor >= 0 ? 0 : errno;
}

int real_set_timer_slack(unsigned long nanoseconds) {
  return prctl(PR_SET_TIMERSLACK, nanoseconds, 0, 0, 0) == 0 ? 0 : errno;
}

}  // namespace

SystemCalls SystemCalls::real() noexcept {
  return {real_lock_all_memory, real_set_thread_scheduler, real_set_thread_affinity, real_open_write_only,
          real_set_timer_slack};
}

TuningResult lock_memory(const SystemCalls& calls) {
  const int error = calls.lock_all_memory(MCL_CURRENT | MCL_FUTURE);
  if (error == 0) {
    return {true, "memory locked (mlockall MCL_CURRENT|MCL_FUTURE): no page faults during ticks"};
  }
  std::string advice;
  if (error == EPERM) {
    advice = "run as root or grant CAP_IPC_LOCK (setcap cap_ipc_lock+ep)";
  } else if (error == ENOMEM) {
    advice = "the memlock limit (" + limit_text(RLIMIT_MEMLOCK) +
             " bytes) is too small: raise it (ulimit -l unlimited, or memlock in /etc/security/limits.conf)";
  } else {
    advice = "check the memlock limit (ulimit -l)";
  }
  return {false, "memory not locked: mlockall(MCL_CURRENT|MCL_FUTURE) failed: " + error_text(error) +
                     "; page faults may delay ticks; " + advice};
}

TuningResult set_fifo_priority(int priority, const SystemCalls& calls) {
  const int lowest = sched_get_priority_min(SCHED_FIFO);
  const int highest = sched_get_priority_max(SCHED_FIFO);
  const std::string what = "SCHED_FIFO priority " + std::to_string(priority) + " not set: ";
  const std::string cost = "; the loop runs under SCHED_OTHER and any busy task can delay its wake-ups";
  if (priority < lowest || priority > highest) {
    return {false, what + "priority must be " + std::to_string(lowest) + ".." + std::to_string(highest) + cost};
  }
  const int error = calls.set_thread_scheduler(SCHED_FIFO, priority);
  if (error == 0) {
    return {true, "loop thread runs SCHED_FIFO at priority " + std::to_string(priority)};
  }
  std::string advice;
  if (error == EPERM) {
    advice =
        "; run as root, grant CAP_SYS_NICE (setcap cap_sys_nice+ep), or raise the real-time priority "
        "limit (currently " +
        limit_text(RLIMIT_RTPRIO) + "; ulimit -r " + std::to_string(priority) +
        ", or rtprio in /etc/security/limits.conf)";
  }
  return {false, what + error_text(error) + cost + advice};
}

TuningResult set_cpu_affinity(std::span<const int> cpus, const SystemCalls& calls) {
  const std::string what = "CPU affinity {" + cpu_list(cpus) + "} not set: ";
  const long online = sysconf(_SC_NPROCESSORS_CONF);
  if (cpus.empty()) {
    return {false, what + "no CPU given"};
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  for (const int cpu : cpus) {
    if (cpu < 0 || cpu >= CPU_SETSIZE) {
      return {false, what + "CPU " + std::to_string(cpu) + " is out of range (this machine has CPUs 0.." +
                         std::to_string(online - 1) + ")"};
    }
    CPU_SET(cpu, &set);
  }
  const int error = calls.set_thread_affinity(set);
  if (error == 0) {
    return {true, "loop thread pinned to CPU " + cpu_list(cpus)};
  }
  std::string advice;
  if (error == EINVAL) {
    advice = "; none of these CPUs is online and allowed (this machine has CPUs 0.." + std::to_string(online - 1) +
             "; a cpuset or container may restrict them further)";
  } else if (error == EPERM) {
    advice = "; run as root or grant CAP_SYS_NICE";
  }
  return {false, what + error_text(error) + "; the scheduler may move the loop between CPUs" + advice};
}

TuningResult set_timer_slack(unsigned long nanoseconds, const SystemCalls& calls) {
  if (nanoseconds == 0) {
    // PR_SET_TIMERSLACK with 0 means "reset to the default", the opposite of what a caller wants.
    return {false, "timer slack not set: 0 would restore the default slack; use 1 ns for the smallest"};
  }
  const int error = calls.set_timer_slack(nanoseconds);
  if (error == 0) {
    return {true, "loop thread timer slack set to " + std::to_string(nanoseconds) + " ns"};
  }
  return {false, "timer slack not set: " + error_text(error) +
                     "; under SCHED_OTHER the kernel may wake the loop up to 50 us late to batch timers"};
}

CpuLatencyRequest::~CpuLatencyRequest() {
  if (descriptor_ >= 0) {
    close(descriptor_);
  }
}

CpuLatencyRequest::CpuLatencyRequest(CpuLatencyRequest&& other) noexcept
    : descriptor_(std::exchange(other.descriptor_, -1)) {}

CpuLatencyRequest& CpuLatencyRequest::operator=(CpuLatencyRequest&& other) noexcept {
  if (this != &other) {
    if (descriptor_ >= 0) {
      close(descriptor_);
    }
    descriptor_ = std::exchange(other.descriptor_, -1);
  }
  return *this;
}

TuningResult CpuLatencyRequest::hold(int microseconds, CpuLatencyRequest& request, const char* path,
                                     const SystemCalls& calls) {
  const std::string what =
      std::string("CPU latency request of ") + std::to_string(microseconds) + " us on " + path + " not held: ";
  const std::string cost = "; idle CPUs may enter deep sleep states and wake the loop late";
  if (microseconds < 0) {
    return {false, what + "the latency must not be negative" + cost};
  }
  int descriptor = -1;
  const int error = calls.open_write_only(path, descriptor);
  if (error != 0) {
    std::string advice = error == EACCES || error == EPERM ? "; run as root" : "";
    return {false, what + error_text(error) + cost + advice};
  }
  const auto value = static_cast<std::int32_t>(microseconds);
  if (write(descriptor, &value, sizeof value) != static_cast<ssize_t>(sizeof value)) {
    const int write_error = errno;
    close(descriptor);
    return {false, what + error_text(write_error) + cost};
  }
  request = CpuLatencyRequest{};
  request.descriptor_ = descriptor;
  return {true, std::string("CPU latency limited to ") + std::to_string(microseconds) + " us (" + path + ")"};
}

bool TuningReport::all_applied() const noexcept {
  for (const auto& result : results) {
    if (!result.applied) {
      return false;
    }
  }
  return true;
}

TuningReport apply_tuning(const TuningOptions& options, const SystemCalls& calls) {
  TuningReport report;
  if (options.lock_memory) {
    report.results.push_back(lock_memory(calls));
  }
  if (!options.cpus.empty()) {
    report.results.push_back(set_cpu_affinity(options.cpus, calls));
  }
  if (options.fifo_priority) {
    report.results.push_back(set_fifo_priority(*options.fifo_priority, calls));
  }
  if (options.timer_slack_ns) {
    report.results.push_back(set_timer_slack(*options.timer_slack_ns, calls));
  }
  if (options.cpu_latency_us) {
    report.results.push_back(
        CpuLatencyRequest::hold(*options.cpu_latency_us, report.cpu_latency, CpuLatencyRequest::default_path, calls));
  }
  return report;
}

bool kernel_is_preempt_rt() {
  std::ifstream file("/sys/kernel/realtime");
  int value = 0;
  return static_cast<bool>(file >> value) && value == 1;
}

}  // namespace hilemu::realtime
