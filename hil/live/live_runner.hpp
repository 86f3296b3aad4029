#pragma once
// `hilemu run` without the command line: a Session driven by the fixed-step loop on
// CLOCK_MONOTONIC, talking to a bus. Threads:
//   the calling thread   runs the loop (and may get SCHED_FIFO, affinity, mlockall): per tick it
//                        drains the received frames, runs Session::tick, sends what it returns and
//                        pops the bus events; nothing on that path blocks or allocates;
//   an I/O thread        runs the io_context of the SocketCanBus (receive, reattach, retries);
//   the notice log       formats log lines (notice_log.hpp), when the caller gives one.
// The bus never stops the loop: link down, removal, error frames and send drops are counted,
// logged by the bus (rate-limited) and reported in the result; the model keeps running.
//
// BusPort is what the loop needs of a bus, so that the same loop runs on SocketCAN (run()) or on
// an in-process substitute (run_with(), benchmarks). TickObserver sees every tick's received and
// sent frames on the loop thread: the hook for recording (issue 5).

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "can_io/bus_event.hpp"
#include "can_io/socketcan_bus.hpp"
#include "realtime/fixed_step_loop.hpp"
#include "realtime/tuning.hpp"
#include "hil/session.hpp"

namespace spdlog {
class logger;
}

namespace hilemu::hil {

class BusPort {
 public:
  virtual ~BusPort() = default;
  // Fills `frames` with frames received since the last call (oldest first); returns how many.
  virtual std::size_t receive(std::span<can::TimedFrame> frames) noexcept = 0;
  virtual can_io::SendStatus send(const Frame& frame) noexcept = 0;
  // Bus events since the last call (one at a time); false when there are none.
  virtual bool poll_event(can_io::BusEvent& event) noexcept = 0;
};

class TickObserver {
 public:
  virtual ~TickObserver() = default;
  // After each tick, on the loop thread; must not block. `timing` is set when the session got new
  // timing figures before this tick (set_timing), else null.
  virtual void on_tick(std::uint64_t tick, std::span<const can::TimedFrame> received, std::span<const Frame> sent,
                       const TimingFigures* timing) noexcept = 0;
  // The frames of Session::finish(), after the last tick.
  virtual void on_finish(std::uint64_t tick, std::span<const Frame> sent) noexcept = 0;
};

struct LiveOptions {
  can_io::BusOptions bus;                   // interface, queues, ... (its logger: the runner's)
  std::optional<std::uint64_t> tick_limit;  // stop after this many ticks (--duration)
  realtime::OverrunPolicy overrun_policy{};
  realtime::TuningOptions tuning;                                   // applied to the loop thread after set-up
  std::chrono::nanoseconds timing_window{std::chrono::seconds(1)};  // status frame latency window
  std::size_t receive_capacity = 4096;                              // frames drained per tick at most
};

struct LiveResult {
  realtime::LoopResult loop;
  realtime::TimingSummary timing;
  std::optional<can_io::BusStatistics> bus;  // SocketCAN only
  std::uint64_t frames_received = 0;
  std::uint64_t frames_sent = 0;                                        // accepted by the bus (sent or queued)
  std::array<std::uint64_t, can_io::send_status_count> send_results{};  // by can_io::SendStatus
  std::array<std::uint64_t, can_io::bus_event_kind_count> events{};     // by can_io::BusEventKind
  std::vector<realtime::TuningResult> tuning;
};

class LiveRunner {
 public:
  LiveRunner(Session& session, LiveOptions options, std::shared_ptr<spdlog::logger> logger,
             TickObserver* observer = nullptr);

  // Opens the SocketCAN bus (throws can_io::TransportError), runs its I/O thread and the loop until
  // a stop request or the tick limit, sends the session's final frames, and stops the I/O thread.
  LiveResult run();
  // The same loop on another bus (the caller runs whatever threads it needs).
  LiveResult run_with(BusPort& bus);

  // For StopOnSignals (async-signal-safe) or another thread.
  realtime::StopFlag& stop_flag() noexcept { return loop_.stop_flag(); }
  // Live statistics, readable from any thread while run() runs.
  const realtime::LoopStatistics& statistics() const noexcept { return loop_.statistics(); }

 private:
  Session& session_;
  LiveOptions options_;
  std::shared_ptr<spdlog::logger> logger_;
  TickObserver* observer_;
  realtime::MonotonicClock clock_;
  realtime::FixedStepLoop loop_;
};

// One line per non-zero counter, for the exit summary.
std::string describe(const LiveResult& result);

}  // namespace hilemu::hil
