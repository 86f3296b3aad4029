#pragma once
// Lock-step (software in the loop, `hilemu run --lock-step`): the loop runs on a virtual clock and,
// before each tick, waits until the ECU's frames that this tick expects have arrived, bounded by a
// timeout of wall time. What a tick expects (docs/realtime.md, "Lock-step"):
//   - tick 0: the ECU's first frame, of any mapped input message: a lock-step ECU announces itself
//     by sending its messages once when it starts (python-can alone may take seconds to import:
//     give a timeout that covers it). Without one within the timeout, the run goes on without
//     ever waiting, as with no ECU (one timeout counted);
//   - tick n >= 1: every mapped input message that has a cycle (GenMsgCycleTime) and has been
//     received at least once is due at tick n when its last frame was applied at tick n - cycle or
//     earlier (cycle in ticks, at least 1); the tick waits until every due message has a frame.
// A frame of a message with a cycle is applied in the tick it is due, never earlier: one that
// arrives early (a fast ECU) is held back until then. So the phase of each message is set once, by
// the tick of its first frame, and every later frame lands on that grid whatever the wall time the
// ECU took: an ECU that sends each of its messages once per cycle (its clock is the emulator's
// frames) gets the same ticks on every run, the run is deterministic by construction. Event
// messages (no cycle) and frames of other ids are applied in the next tick and never waited for. A
// wait that times out is counted and the tick runs with what arrived; a message that keeps missing
// its cycle costs one timeout per tick it is due, and its next frame sets its phase anew.
//
// The gate does not read the buses itself: the runner gives it the drain that takes frames from the
// buses and stages them here (stage()), and asks for each tick's frames (release()).

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "can/timed_frame.hpp"
#include "realtime/clock.hpp"
#include "realtime/function_ref.hpp"
#include "realtime/stop_flag.hpp"
#include "hil/signal_mapping.hpp"

namespace hilemu::hil {

class LockStepGate final : public realtime::StepGate {
 public:
  // `capacity`: frames the stage holds (set-up allocates it; the tick path never allocates).
  LockStepGate(const SignalMapping& mapping, std::chrono::nanoseconds step, std::chrono::nanoseconds timeout,
               std::size_t capacity);

  // Before the loop starts: the runner's drain (takes every frame waiting on the buses and stage()s
  // it) and the loop's stop flag (a stop ends a wait).
  void bind(realtime::FunctionRef<void()> drain, const realtime::StopFlag& stop) noexcept {
    drain_ = drain;
    stop_ = &stop;
  }
  // A frame from the buses, with its channel. False when the stage is full: the frame is dropped and
  // counted (dropped()); the run is then no longer deterministic, which the summary says.
  bool stage(const can::TimedFrame& frame) noexcept;
  // Moves the frames that tick `tick` applies into `frames` (in arrival order); returns how many.
  std::size_t release(std::uint64_t tick, std::span<can::TimedFrame> frames) noexcept;
  // A tick has run (its frames are sent): the next wait is for the tick after it.
  void tick_ran(std::uint64_t index) noexcept { next_tick_ = index + 1; }

  void wait_for_peer() noexcept override;

  std::uint64_t timeouts() const noexcept { return timeouts_; }
  std::uint64_t waits() const noexcept { return waits_; }
  std::uint64_t dropped() const noexcept { return dropped_; }

 private:
  struct Expected {
    can::Channel bus = 0;
    std::uint32_t id = 0;
    bool extended = false;
    std::uint64_t cycle_ticks = 1;
    std::optional<std::uint64_t> last_applied;  // tick that applied its latest frame
  };
  bool ready(std::uint64_t tick) const noexcept;
  Expected* expected_of(const can::TimedFrame& frame) noexcept;
  static bool due(const Expected& message, std::uint64_t tick) noexcept {
    return message.cycle_ticks == 0 || !message.last_applied || *message.last_applied + message.cycle_ticks <= tick;
  }

  std::vector<Expected> expected_;       // every mapped input message, cycle or not (the first-frame rule)
  std::vector<can::TimedFrame> staged_;  // arrived, not yet applied, in arrival order
  std::size_t capacity_;
  std::chrono::nanoseconds timeout_;
  const realtime::StopFlag* stop_ = nullptr;
  std::optional<realtime::FunctionRef<void()>> drain_;
  std::uint64_t next_tick_ = 0;
  bool peer_seen_ = false;
  std::uint64_t timeouts_ = 0;
  std::uint64_t waits_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace hilemu::hil
