#include "hil/background_task.hpp"

#include <pthread.h>
#include <sched.h>

namespace hilemu::hil {

BackgroundTask::~BackgroundTask() {
  if (busy_) {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [this] { return done_; });
  }
}

void BackgroundTask::start(std::function<void()> work) {
  {
    const std::lock_guard lock(mutex_);
    work_ = std::move(work);
    done_ = false;
    error_ = nullptr;
  }
  busy_ = true;
  if (!thread_.joinable()) {
    thread_ = std::jthread([this](const std::stop_token& stop) { loop(stop); });
  } else {
    changed_.notify_all();
  }
}

void BackgroundTask::wait() {
  if (!busy_) return;
  std::exception_ptr error;
  {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [this] { return done_; });
    error = error_;
    error_ = nullptr;
  }
  busy_ = false;
  if (error) std::rethrow_exception(error);
}

void BackgroundTask::loop(const std::stop_token& stop) {
  const sched_param normal{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);  // lowering is always allowed
  std::unique_lock lock(mutex_);
  while (true) {
    changed_.wait(lock, stop, [this] { return static_cast<bool>(work_); });
    if (stop.stop_requested()) return;
    std::function<void()> work = std::move(work_);
    work_ = nullptr;
    lock.unlock();
    std::exception_ptr error;
    try {
      work();
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    error_ = error;
    done_ = true;
    changed_.notify_all();
  }
}

}  // namespace hilemu::hil
