#pragma once
// The ticks a ReplayInput runs, in order, and what each one applies. `hilemu replay` steps a session
// through them (replay.cpp), `hilemu scenario inputs` turns them into the model inputs of each step
// (input_log.cpp), and the tests compare the two: all must agree on which tick a frame is applied in,
// which ticks never ran and where the run ends, so the walk is written once, here.
//
// Ticks run one after the other from 0 until input.last_tick has run, a tick without an entry in
// input.ticks with no frame. The ticks a recording skipped (ReplayTick::skipped_before, loop overruns)
// are passed over: when the walk reaches the first of them it goes on with the entry's tick, and that
// step says how many it passed over. An entry beyond input.last_tick is not reached (unless a skip
// leads to it, which a recording that reads without error never has).

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "can/timed_frame.hpp"
#include "hil/replay/replay_input.hpp"

namespace hilemu::hil {

class TickWalk {
 public:
  // One tick that runs.
  struct Step {
    std::uint64_t tick = 0;
    std::uint64_t skipped_before = 0;         // ticks tick - skipped_before .. tick - 1 were passed over
    std::span<const can::TimedFrame> frames;  // applied in this tick, in order; valid until the next next()
    const ReplayTick* entry = nullptr;        // this tick's entry in input.ticks (its timing), if any
  };

  // The walk must not outlive `input`.
  explicit TickWalk(const ReplayInput& input) : input_(input) {}

  // The next tick that runs, or nothing once input.last_tick has run.
  std::optional<Step> next() {
    if (tick_ > input_.last_tick) return std::nullopt;
    Step step;
    step.tick = tick_;
    if (next_entry_ < input_.ticks.size()) {
      const ReplayTick& entry = input_.ticks[next_entry_];
      if (entry.skipped_before != 0 && tick_ + entry.skipped_before == entry.tick) {
        step.tick = entry.tick;
        step.skipped_before = entry.skipped_before;
      }
      if (entry.tick == step.tick) {
        frames_.clear();
        input_.frames.append_to(frames_, entry.first_frame, entry.frame_count);
        step.frames = frames_;
        step.entry = &entry;
        ++next_entry_;
      }
    }
    tick_ = step.tick + 1;
    return step;
  }

 private:
  const ReplayInput& input_;
  std::vector<can::TimedFrame> frames_;  // the step's, out of the input's compact store
  std::size_t next_entry_ = 0;           // into input.ticks: the first entry not yet applied
  std::uint64_t tick_ = 0;               // the tick the walk is at
};

}  // namespace hilemu::hil
