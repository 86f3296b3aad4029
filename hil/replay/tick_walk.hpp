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
// leads to it, which a recording that reads without error never has). The entries are read as the
// walk reaches them (input.ticks->open()), one ahead: a walk holds two ticks' frames, not the input's.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <utility>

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
    const ReplayTick* entry = nullptr;        // this tick's entry (its timing), if any; valid as long
  };

  // Throws what the input's reader throws (ReplayError: a file that changed since the first pass).
  explicit TickWalk(const ReplayInput& input)
      : last_tick_(input.last_tick), reader_(input.ticks ? input.ticks->open() : nullptr) {
    read_ahead();
  }

  // The next tick that runs, or nothing once input.last_tick has run.
  std::optional<Step> next() {
    if (tick_ > last_tick_) return std::nullopt;
    Step step;
    step.tick = tick_;
    if (has_ahead_) {
      if (ahead_.skipped_before != 0 && tick_ + ahead_.skipped_before == ahead_.tick) {
        step.tick = ahead_.tick;
        step.skipped_before = ahead_.skipped_before;
      }
      if (ahead_.tick == step.tick) {
        std::swap(current_, ahead_);
        step.frames = current_.frames;
        step.entry = &current_;
        if (step.tick < last_tick_) {
          read_ahead();
        } else {
          has_ahead_ = false;
        }
      }
    }
    tick_ = step.tick + 1;
    return step;
  }

 private:
  void read_ahead() { has_ahead_ = reader_ != nullptr && reader_->next(ahead_); }

  std::uint64_t last_tick_ = 0;
  std::unique_ptr<ReplayTickReader> reader_;
  ReplayTick current_;  // the entry of the step handed out last
  ReplayTick ahead_;    // the next entry, not yet reached
  bool has_ahead_ = false;
  std::uint64_t tick_ = 0;  // the tick the walk is at
};

}  // namespace hilemu::hil
