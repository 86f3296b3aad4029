#pragma once
// The fixed-step loop: calls a callback once per tick on an absolute deadline grid,
//   deadline(n) = origin + n * step,   simulated_time(n) = n * step,
// where origin is one step after clock.now() when run() starts, so that every tick, tick 0
// included, begins with a real timer wake-up (its latency is a true sample). Each deadline is computed
// from the tick index, never by adding steps to the previous wake-up, so late wake-ups never
// accumulate into drift: the loop stays phase-locked to the clock for as long as it runs.
//
// Overruns (the callback ends after the next tick's deadline): the loop never sleeps to make up for
// it and never shifts the grid. It runs the missed ticks late, back to back, so that simulated time
// catches up with the clock, as long as it is at most `max_catch_up_ticks` behind; further behind
// (a stall: swap, SIGSTOP, a debugger, a host hiccup), running the whole backlog would flood the
// bus with stale frames, so the older missed ticks are skipped (counted, and reported to the next
// tick in Tick::skipped_before) and the loop rejoins the grid at the newest passed deadline. Either
// way tick n always means simulated time n * step = wall time since origin; a callback that must
// integrate through skipped ticks (the model) advances by (skipped_before + 1) steps.
//
// Statistics per tick (see loop_statistics.hpp): wake-up latency (ticks that slept: the kernel's
// timer latency), start latency (every tick, catch-up ticks included: how late the callback began),
// compute time (the callback's duration); overruns and skipped ticks are counted.
//
// Stop: request_stop() (or a signal handler via stop_flag(), see stop_flag.hpp) makes the loop
// finish the tick in progress and return; it is checked before each tick and when a signal
// interrupts the sleep. Requested from another thread without a signal, it is noticed at the next
// deadline at the latest. run() does not clear a pending request (a Ctrl-C during setup stops the
// loop before its first tick); stop_flag().reset() does.

#include <concepts>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <type_traits>

#include "realtime/clock.hpp"
#include "realtime/function_ref.hpp"
#include "realtime/loop_statistics.hpp"
#include "realtime/stop_flag.hpp"

namespace hilemu::realtime {

struct OverrunPolicy {
  // How many ticks behind the grid the loop may be and still run every missed tick.
  std::uint64_t max_catch_up_ticks = 10;

  // Run only the newest passed deadline (late by less than one step), skip the older ones.
  static constexpr OverrunPolicy skip_missed() noexcept { return {1}; }
  // Run every tick, however late (what cyclictest does): never skips, may burst after a stall.
  static constexpr OverrunPolicy catch_up_always() noexcept { return {std::numeric_limits<std::uint64_t>::max()}; }
};

struct LoopConfig {
  Nanoseconds step{1'000'000};  // 1 ms
  OverrunPolicy overrun_policy{};
  std::optional<std::uint64_t> tick_limit{};  // run ticks with index < tick_limit, then return
};

struct Tick {
  std::uint64_t index = 0;           // grid slot
  Nanoseconds deadline{0};           // origin + index * step, in the clock's time base
  Nanoseconds simulated_time{0};     // index * step
  std::uint64_t skipped_before = 0;  // grid slots skipped right before this tick (overrun policy)
};

enum class StopReason { stop_requested, tick_limit_reached, callback_returned_false };

struct LoopResult {
  StopReason reason = StopReason::stop_requested;
  std::uint64_t ticks_run = 0;   // callbacks called by this run()
  std::uint64_t next_index = 0;  // the grid slot the loop would have run next
};

class FixedStepLoop {
 public:
  // Throws std::invalid_argument when step is not positive.
  FixedStepLoop(Clock& clock, LoopConfig config);

  // Calls callback(const Tick&) once per tick on the calling thread. The callback returns void, or
  // bool (false = stop after this tick). Exceptions from the callback end run() and propagate.
  template <typename Callback>
  requires std::invocable<Callback&, const Tick&> LoopResult run(Callback&& callback) {
    using Result = std::invoke_result_t<Callback&, const Tick&>;
    if constexpr (std::is_void_v<Result>) {
      auto continue_always = [&callback](const Tick& tick) {
        std::invoke(callback, tick);
        return true;
      };
      return run_ticks(continue_always);
    } else {
      static_assert(std::is_convertible_v<Result, bool>, "the tick callback returns void or bool");
      return run_ticks(callback);
    }
  }

  void request_stop() noexcept { stop_.request(); }  // async-signal-safe, any thread
  StopFlag& stop_flag() noexcept { return stop_; }
  const LoopStatistics& statistics() const noexcept { return statistics_; }
  const LoopConfig& config() const noexcept { return config_; }

 private:
  LoopResult run_ticks(FunctionRef<bool(const Tick&)> callback);

  Clock& clock_;
  LoopConfig config_;
  StopFlag stop_;
  LoopStatistics statistics_;
};

}  // namespace hilemu::realtime
