#pragma once
// `hilemu run` without the command line: a Session driven by the fixed-step loop on
// CLOCK_MONOTONIC (or, in lock-step, on a virtual clock that waits for the ECU's frames of each
// tick: lock_step_gate.hpp), talking to one or more buses. Threads:
//   the calling thread   runs the loop (and may get SCHED_FIFO, affinity, mlockall): per tick it
//                        drains the received frames of every bus (bus 0 first), runs Session::tick,
//                        sends each frame it returns on its bus and pops the bus events; nothing on
//                        that path blocks or allocates;
//   an I/O thread        runs the io_context of the SocketCAN buses (socketcan_ports.hpp);
//   the notice log       formats log lines (notice_log.hpp), when the caller gives one.
// The bus never stops the loop: link down, removal, error frames and send drops are counted,
// logged by the bus (rate-limited) and reported in the result; the model keeps running.
//
// BusPort is what the loop needs of one bus, so that the same loop runs on SocketCAN
// (socketcan_ports.hpp) or on an in-process substitute (tests, benchmarks). The caller builds one
// port per bus of the mapping, in the order of SignalMapping::buses: port i is can::Channel i.
// TickObserver sees every tick's received and sent frames on the loop thread: the recording hook.

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "can/timed_frame.hpp"
#include "can_io/bus_event.hpp"
#include "can_io/bus_statistics.hpp"
#include "can_io/socketcan_bus.hpp"
#include "realtime/fixed_step_loop.hpp"
#include "realtime/tuning.hpp"
#include "hil/control/command_channel.hpp"
#include "hil/live/lock_step_gate.hpp"
#include "hil/session.hpp"

namespace spdlog {
class logger;
}

namespace hilemu::hil {

class BusPort {
 public:
  virtual ~BusPort() = default;
  // Fills `frames` with frames received since the last call (oldest first); returns how many. The
  // runner sets their channel.
  virtual std::size_t receive(std::span<can::TimedFrame> frames) noexcept = 0;
  virtual can_io::SendStatus send(const Frame& frame) noexcept = 0;
  // An error frame (an injected fault, docs/faults.md); a port that cannot send one refuses it.
  virtual can_io::SendStatus send_error_frame(const Frame&) noexcept { return can_io::SendStatus::invalid_frame; }
  // Bus events since the last call (one at a time); false when there are none.
  virtual bool poll_event(can_io::BusEvent& event) noexcept = 0;
};

// The recording hook; also takes the record of each applied control command (on_command, before
// the tick it applies to).
class TickObserver : public control::CommandRecordSink {
 public:
  virtual ~TickObserver() = default;
  // After each tick, on the loop thread; must not block. `timing` is set when the session got new
  // timing figures before this tick (set_timing), else null. Frames carry their bus (channel).
  virtual void on_tick(std::uint64_t tick, std::span<const can::TimedFrame> received,
                       std::span<const can::TimedFrame> sent, const TimingFigures* timing) noexcept = 0;
  // The frames of Session::finish(), after the last tick.
  virtual void on_finish(std::uint64_t tick, std::span<const can::TimedFrame> sent) noexcept = 0;
};

struct LiveOptions {
  std::optional<std::uint64_t> tick_limit;  // stop after this many ticks (--duration)
  realtime::OverrunPolicy overrun_policy{};
  realtime::TuningOptions tuning;                                   // applied to the loop thread after set-up
  std::chrono::nanoseconds timing_window{std::chrono::seconds(1)};  // status frame latency window
  std::size_t receive_capacity = 4096;                              // frames drained per tick at most (all buses)
  // Set: lock-step (lock_step_gate.hpp) on a virtual clock, each wait for the ECU bounded by this
  // much wall time; unset: real time on CLOCK_MONOTONIC.
  std::optional<std::chrono::nanoseconds> lock_step_timeout;
  // With a scenario (SessionOptions::scenario): stop after the tick in which its manoeuvre ended.
  bool stop_when_manoeuvre_ends = true;
  // Set: the live control API's commands (hil/control/) are applied at each tick boundary; a
  // `stop` ends the run after its tick (LoopResult reason: callback_returned_false, LiveResult::
  // stopped_by_control).
  control::CommandChannel* control = nullptr;
};

// What lock-step waited for (LiveResult::lock_step, set only in lock-step).
struct LockStepResult {
  std::uint64_t waits = 0;     // ticks that had to wait for the ECU
  std::uint64_t timeouts = 0;  // waits that ran out of time: the tick ran without the ECU's frames
  // Frames dropped because more arrived ahead of their tick than the stage holds (receive_capacity):
  // a flooding peer; the run is no longer deterministic.
  std::uint64_t dropped_frames = 0;
};

// What one bus saw during a run.
struct BusResult {
  std::uint64_t frames_received = 0;
  std::uint64_t frames_sent = 0;                                        // accepted by the bus (sent or queued)
  std::array<std::uint64_t, can_io::send_status_count> send_results{};  // by can_io::SendStatus
  std::array<std::uint64_t, can_io::bus_event_kind_count> events{};     // by can_io::BusEventKind
  std::optional<can_io::BusStatistics> statistics;                      // SocketCAN only (filled by its owner)
};

struct LiveResult {
  realtime::LoopResult loop;
  realtime::TimingSummary timing;
  std::vector<BusResult> buses;       // per port, in channel order
  std::uint64_t frames_received = 0;  // all buses
  std::uint64_t frames_sent = 0;
  std::vector<realtime::TuningResult> tuning;
  std::optional<LockStepResult> lock_step;
  bool stopped_by_control = false;  // a `stop` command ended the run
};

class LiveRunner {
 public:
  LiveRunner(Session& session, LiveOptions options, std::shared_ptr<spdlog::logger> logger,
             TickObserver* observer = nullptr);

  // Runs the loop on these buses (ports[i] is channel i; the caller runs whatever threads they need)
  // until a stop request or the tick limit, then sends the session's final frames.
  LiveResult run(std::span<BusPort* const> ports);
  LiveResult run(BusPort& port);  // one bus

  // For StopOnSignals (async-signal-safe) or another thread.
  realtime::StopFlag& stop_flag() noexcept { return loop_.stop_flag(); }
  // Live statistics, readable from any thread while run() runs.
  const realtime::LoopStatistics& statistics() const noexcept { return loop_.statistics(); }

 private:
  Session& session_;
  LiveOptions options_;
  std::shared_ptr<spdlog::logger> logger_;
  TickObserver* observer_;
  realtime::MonotonicClock monotonic_clock_;
  std::unique_ptr<LockStepGate> gate_;  // lock-step only
  std::unique_ptr<realtime::LockStepClock> lock_step_clock_;
  realtime::FixedStepLoop loop_;
};

}  // namespace hilemu::hil
