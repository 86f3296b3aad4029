#pragma once
// A stop request that a signal handler may set: the loop polls it before every tick and when a
// signal interrupts its sleep, finishes the tick in progress and returns.
//
// StopOnSignals installs SIGINT/SIGTERM (by default) handlers that set one StopFlag, and restores
// the previous handlers when it goes out of scope. A second signal while a stop is already pending
// terminates the process the default way, so a program stuck in a callback can still be killed by
// a second Ctrl-C. Only one StopOnSignals may exist at a time (signal dispositions are process-wide).

#include <atomic>
#include <csignal>
#include <initializer_list>
#include <vector>

namespace hilemu::realtime {

class StopFlag {
 public:
  void request() noexcept { requested_.store(true, std::memory_order_release); }  // async-signal-safe
  bool requested() const noexcept { return requested_.load(std::memory_order_acquire); }
  void reset() noexcept { requested_.store(false, std::memory_order_release); }

 private:
  std::atomic<bool> requested_{false};
  static_assert(std::atomic<bool>::is_always_lock_free, "a signal handler may only touch lock-free atomics");
};

class StopOnSignals {
 public:
  // Throws std::logic_error when another StopOnSignals is alive, std::system_error when sigaction fails.
  explicit StopOnSignals(StopFlag& flag, std::initializer_list<int> signals = {SIGINT, SIGTERM});
  ~StopOnSignals();
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  struct Saved {
    int signal;
    struct sigaction action;
  };
  std::vector<Saved> saved_;
};

}  // namespace hilemu::realtime
