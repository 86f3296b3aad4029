#include "hil/live/lock_step_gate.hpp"

#include <thread>

namespace hilemu::hil {
namespace {

// How often a waiting gate looks at the buses again: short against a step, long enough not to
// take a core from the ECU it waits for (in a TCG VM, the same core).
constexpr std::chrono::microseconds poll_interval{50};

}  // namespace

LockStepGate::LockStepGate(const SignalMapping& mapping, std::chrono::nanoseconds step,
                           std::chrono::nanoseconds timeout, std::size_t capacity)
    : capacity_(capacity), timeout_(timeout) {
  staged_.reserve(capacity_);
  for (const InputMapping& input : mapping.inputs) {
    Expected message;
    message.bus = input.bus;
    message.id = input.message->id();
    message.extended = input.message->is_extended();
    if (const auto cycle = input.message->cycle_time()) {
      const auto ticks = std::chrono::duration_cast<std::chrono::nanoseconds>(*cycle) / step;
      message.cycle_ticks = ticks < 1 ? 1 : static_cast<std::uint64_t>(ticks);
    } else {
      message.cycle_ticks = 0;  // an event message: never due
    }
    expected_.push_back(message);
  }
}

LockStepGate::Expected* LockStepGate::expected_of(const can::TimedFrame& frame) noexcept {
  for (Expected& message : expected_) {
    if (message.bus == frame.channel && message.id == frame.frame.id && message.extended == frame.frame.extended) {
      return &message;
    }
  }
  return nullptr;
}

bool LockStepGate::stage(const can::TimedFrame& frame) noexcept {
  if (staged_.size() >= capacity_) {
    ++dropped_;
    return false;
  }
  staged_.push_back(frame);
  return true;
}

std::size_t LockStepGate::release(std::uint64_t tick, std::span<can::TimedFrame> frames) noexcept {
  std::size_t released = 0;
  std::size_t kept = 0;
  for (const can::TimedFrame& frame : staged_) {
    Expected* message = expected_of(frame);
    if (released < frames.size() && (message == nullptr || due(*message, tick))) {
      frames[released++] = frame;
      if (message != nullptr) {
        message->last_applied = tick;
        peer_seen_ = true;
      }
    } else {
      staged_[kept++] = frame;
    }
  }
  staged_.resize(kept);
  return released;
}

bool LockStepGate::ready(std::uint64_t tick) const noexcept {
  if (!peer_seen_) {
    // Tick 0: any frame of a mapped input message announces the ECU.
    for (const can::TimedFrame& frame : staged_) {
      for (const Expected& message : expected_) {
        if (message.bus == frame.channel && message.id == frame.frame.id && message.extended == frame.frame.extended) {
          return true;
        }
      }
    }
    return false;
  }
  for (const Expected& message : expected_) {
    if (message.cycle_ticks == 0 || !message.last_applied || !due(message, tick)) continue;
    bool staged = false;
    for (const can::TimedFrame& frame : staged_) {
      staged = staged || (message.bus == frame.channel && message.id == frame.frame.id &&
                          message.extended == frame.frame.extended);
    }
    if (!staged) return false;
  }
  return true;
}

void LockStepGate::wait_for_peer() noexcept {
  const std::uint64_t tick = next_tick_;
  // Without an ECU after tick 0's wait, nothing is ever due.
  if (!peer_seen_ && tick > 0) return;
  if (drain_) (*drain_)();
  if (ready(tick)) return;
  ++waits_;
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    std::this_thread::sleep_for(poll_interval);
    if (drain_) (*drain_)();
    if (ready(tick) || (stop_ != nullptr && stop_->requested())) return;
    if (std::chrono::steady_clock::now() - start >= timeout_) {
      ++timeouts_;
      return;
    }
  }
}

}  // namespace hilemu::hil
