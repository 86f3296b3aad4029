#include "realtime/stop_flag.hpp"

#include <cerrno>
#include <stdexcept>
#include <string>
#include <system_error>

namespace hilemu::realtime {

namespace {

std::atomic<StopFlag*> signal_target{nullptr};
static_assert(std::atomic<StopFlag*>::is_always_lock_free);

extern "C" void handle_stop_signal(int signal_number) {
  StopFlag* flag = signal_target.load(std::memory_order_acquire);
  if (flag == nullptr) {
    return;
  }
  if (flag->requested()) {
    // Second signal: the clean stop did not happen; die as if we had no handler.
    std::signal(signal_number, SIG_DFL);
    std::raise(signal_number);
    return;
  }
  flag->request();
}

}  // namespace

StopOnSignals::StopOnSignals(StopFlag& flag, std::initializer_list<int> signals) {
  StopFlag* expected = nullptr;
  if (!signal_target.compare_exchange_strong(expected, &flag)) {
    throw std::logic_error("StopOnSignals: another instance already owns the stop signals");
  }
  struct sigaction action {};
  action.sa_handler = handle_stop_signal;
  sigemptyset(&action.sa_mask);
  // SA_RESTART keeps other threads' blocking calls going; clock_nanosleep is never restarted
  // (signal(7)), so the loop's sleep still returns EINTR and the loop sees the request at once.
  action.sa_flags = SA_RESTART;
  for (const int signal_number : signals) {
    Saved saved{signal_number, {}};
    if (sigaction(signal_number, &action, &saved.action) != 0) {
      const int error = errno;
      for (auto& previous : saved_) {
        sigaction(previous.signal, &previous.action, nullptr);
      }
      signal_target.store(nullptr, std::memory_order_release);
      throw std::system_error(error, std::generic_category(),
                              "StopOnSignals: cannot install handler for signal " + std::to_string(signal_number));
    }
    saved_.push_back(saved);
  }
}

StopOnSignals::~StopOnSignals() {
  for (auto& previous : saved_) {
    sigaction(previous.signal, &previous.action, nullptr);
  }
  signal_target.store(nullptr, std::memory_order_release);
}

}  // namespace hilemu::realtime
