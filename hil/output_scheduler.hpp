#pragma once
// The sending side of a session: each output message goes out on its own cycle, phase-aligned to
// the tick grid (message m is due at tick n when n >= phase_m and (n - phase_m) % period_m == 0,
// with period and phase in ticks); after skipped ticks, a message due during the gap goes out once,
// late, in the tick that ends the gap. Frames are encoded from the model outputs just computed: unit conversion,
// saturation to the signal's range (counted), the alive counter (+1 per transmission), the CRC
// last. Multiplexed messages send their pages in turn. Once the model has faulted
// (StatusValues::model_faults), the messages with a model signal follow the mapping's on_fault:
// left out ("stop") or sent with each model signal at its invalid raw value ("invalid"); messages
// of status quantities only go on unchanged. Allocation-free after construction.

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "can/frame.hpp"
#include "hil/notice.hpp"
#include "hil/output_source.hpp"
#include "hil/signal_mapping.hpp"

namespace hilemu::hil {

// What may change an output signal's physical value (DBC unit) between its conversion and its
// encoding: the fault stage's signal faults (hil/faults/fault_stage.hpp). Called only for the
// outputs whose flag is set, so outputs without a signal fault cost one byte test per frame.
class SignalValueFilter {
 public:
  virtual double filter(std::size_t output, std::uint32_t signal_index, std::uint64_t tick, double value) noexcept = 0;

 protected:
  ~SignalValueFilter() = default;
};

struct OutputStatistics {
  std::uint64_t frames = 0;
  std::uint64_t saturated_values = 0;
  std::uint64_t not_finite_values = 0;
};

class OutputScheduler {
 public:
  // Cycles and phases that are not whole multiples of the step are rounded to the nearest tick
  // (at least one); each such rounding is described in `warnings`.
  OutputScheduler(const SignalMapping& mapping, std::chrono::nanoseconds step, std::vector<std::string>& warnings);

  // Whether an output is due at a tick in [first, last].
  bool any_due(std::uint64_t first, std::uint64_t last) const noexcept;
  // Appends one frame of each output due at a tick in [first, last] to `frames` (whose capacity
  // must hold every output); `last` is the tick being run.
  void emit_due(std::uint64_t first, std::uint64_t last, const SourceContext& context,
                std::vector<can::TimedFrame>& frames, NoticeSink* notices) noexcept;
  // Appends one frame of each output that carries status.emulator_state (the page holding it).
  void emit_final_status(std::uint64_t tick, const SourceContext& context, std::vector<can::TimedFrame>& frames,
                         NoticeSink* notices) noexcept;

  // `filtered` has one flag per output (nonzero: `filter` sees its numeric signals); both outlive
  // the scheduler.
  void set_signal_filter(SignalValueFilter* filter, const std::uint8_t* filtered) noexcept {
    filter_ = filter;
    filtered_ = filtered;
  }

  const OutputStatistics& statistics(std::size_t output) const noexcept { return states_[output].statistics; }
  std::uint64_t period_ticks(std::size_t output) const noexcept { return states_[output].period; }
  std::uint64_t phase_ticks(std::size_t output) const noexcept { return states_[output].phase; }
  std::uint64_t saturated_values() const noexcept { return saturated_; }

 private:
  struct State {
    bool due_in(std::uint64_t first, std::uint64_t last) const noexcept;

    std::uint64_t period = 1;
    std::uint64_t phase = 0;
    std::uint64_t counter = 0;
    std::size_t next_page = 0;
    std::optional<std::size_t> status_page;  // the page with status.emulator_state
    bool reads_model = false;                // a signal of a page comes from the model (not status.*)
    OutputStatistics statistics;
  };

  // Appends a frame on the output's bus to `frames` and returns it for encode().
  Frame& next_frame(std::size_t output, std::vector<can::TimedFrame>& frames) const noexcept;
  void encode(std::size_t output, std::size_t page, std::uint64_t tick, const SourceContext& context, Frame& frame,
              NoticeSink* notices) noexcept;

  const SignalMapping& mapping_;
  std::vector<State> states_;
  std::uint64_t saturated_ = 0;
  SignalValueFilter* filter_ = nullptr;
  const std::uint8_t* filtered_ = nullptr;
};

}  // namespace hilemu::hil
