#pragma once
// One piece of work at a time on a thread of its own, for what must not run inside a real-time tick:
// a finished run's analysis (filtering and metrics over the whole recording) takes milliseconds,
// against a 1 ms step. The owner starts the work and waits for it at a tick it fixed in advance, so
// when the work really ran changes nothing the run computes (deterministic by construction).
// The thread runs under SCHED_OTHER whatever its creator's policy: a thread started from the
// SCHED_FIFO loop would inherit its policy and, at equal priority, keep the loop from running.

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <stop_token>
#include <thread>

namespace hilemu::hil {

class BackgroundTask {
 public:
  BackgroundTask() = default;
  ~BackgroundTask();  // waits for the work in hand, then ends the thread
  BackgroundTask(const BackgroundTask&) = delete;
  BackgroundTask& operator=(const BackgroundTask&) = delete;

  // Hands `work` to the thread (started with the first work). Precondition: !busy().
  void start(std::function<void()> work);
  // Blocks until the work started last is done; rethrows what it threw. Nothing to do when idle.
  void wait();
  bool busy() const noexcept { return busy_; }

 private:
  void loop(const std::stop_token& stop);

  std::mutex mutex_;
  std::condition_variable_any changed_;
  std::function<void()> work_;  // set: handed over, not yet taken by the thread
  bool done_ = false;           // the work handed over last has finished
  std::exception_ptr error_;
  bool busy_ = false;  // started and not yet waited for (the owner's view)
  std::jthread thread_;  // last: stopped and joined before the members it uses go
};

}  // namespace hilemu::hil
