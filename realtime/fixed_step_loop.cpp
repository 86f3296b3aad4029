#include "realtime/fixed_step_loop.hpp"

#include <stdexcept>
#include <string>

namespace hilemu::realtime {

FixedStepLoop::FixedStepLoop(Clock& clock, LoopConfig config) : clock_(clock), config_(config) {
  if (config_.step.count() <= 0) {
    throw std::invalid_argument("fixed-step loop: step must be positive, got " + std::to_string(config_.step.count()) +
                                " ns");
  }
}

LoopResult FixedStepLoop::run_ticks(FunctionRef<bool(const Tick&)> callback) {
  const Nanoseconds step = config_.step;
  const Nanoseconds origin = clock_.now() + step;
  const std::uint64_t max_catch_up = config_.overrun_policy.max_catch_up_ticks;
  const auto deadline_of = [&](std::uint64_t index) { return origin + step * static_cast<Nanoseconds::rep>(index); };

  LoopResult result;
  std::uint64_t index = 0;
  std::uint64_t skipped_before = 0;
  const auto finish = [&](StopReason reason) {
    result.reason = reason;
    result.next_index = index;
    return result;
  };

  for (;;) {
    if (config_.tick_limit && index >= *config_.tick_limit) {
      return finish(StopReason::tick_limit_reached);
    }
    if (stop_.requested()) {
      return finish(StopReason::stop_requested);
    }

    const Nanoseconds deadline = deadline_of(index);
    Nanoseconds start = clock_.now();
    const bool slept = start < deadline;
    if (slept) {
      while (clock_.sleep_until(deadline) == SleepResult::interrupted) {
        if (stop_.requested()) {
          return finish(StopReason::stop_requested);
        }
      }
      if (stop_.requested()) {
        return finish(StopReason::stop_requested);
      }
      start = clock_.now();
    }

    const Tick tick{index, deadline, step * static_cast<Nanoseconds::rep>(index), skipped_before};
    const bool keep_going = callback(tick);
    const Nanoseconds end = clock_.now();
    statistics_.record_tick(slept, start - deadline, end - start);
    ++result.ticks_run;

    std::uint64_t next = index + 1;
    skipped_before = 0;
    if (end > deadline_of(next)) {
      statistics_.record_overrun();
      // Grid slots whose deadline has passed and that have not run: next .. newest_passed.
      const auto newest_passed = static_cast<std::uint64_t>((end - origin) / step);
      const std::uint64_t behind = newest_passed - index;
      if (behind > max_catch_up) {
        skipped_before = behind - 1;
        statistics_.record_skipped(skipped_before);
        next = newest_passed;
      }
    }
    index = next;

    if (!keep_going) {
      return finish(StopReason::callback_returned_false);
    }
  }
}

}  // namespace hilemu::realtime
