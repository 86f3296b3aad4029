#pragma once
// The fault stage of the session (docs/design.md, "Where the next things go"; docs/faults.md): the
// faults of a run, driven by the tick index alone, at three points of Session::tick():
//   begin_tick()        first: which faults act in this tick
//   ignores()           per received frame, before the input monitor (ignore_input)
//   filter()            per output signal, between conversion and encoding (signal faults: the
//                       counter and CRC computed after it stay valid)
//   process_outputs()   on the encoded frames, before they are returned (message faults, delayed
//                       frames, error frames and floods added)
// Faults enter at set-up (the schedule) or at a tick boundary (add(), clear()); everything a fault
// needs (delay buffers, history) is allocated then, never per tick. At most max_faults at once.

#include <chrono>
#include <cstdint>
#include <deque>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "can/timed_frame.hpp"
#include "hil/faults/fault_schedule.hpp"
#include "hil/faults/fault_spec.hpp"
#include "hil/output_scheduler.hpp"
#include "hil/signal_mapping.hpp"

namespace hilemu::hil::faults {

inline constexpr std::uint64_t open_end = std::numeric_limits<std::uint64_t>::max();

// Faults over are listed (status, summary) up to this many, the latest; the earlier ones are counted
// only, so that a soak run injecting faults for days keeps its memory and its status answers bounded
// (every fault is in the recording's control.log or schedule all the same).
inline constexpr std::size_t max_listed_finished_faults = 256;

// One fault of the run as it stands (for the summary and the control API's status).
struct FaultStatus {
  std::string name;
  FaultKind kind = FaultKind::stuck;
  std::string target;
  std::uint64_t start = 0;
  std::uint64_t end = open_end;       // exclusive; open_end: until the end of the run
  std::uint64_t frames_affected = 0;  // frames changed, dropped, delayed, ignored or added
  bool cleared = false;
};

// The finished faults no longer listed (max_listed_finished_faults).
struct UnlistedFaults {
  std::uint64_t count = 0;
  std::uint64_t frames_affected = 0;
};

class FaultStage final : public SignalValueFilter {
 public:
  // Throws FaultError when the schedule has more than max_faults faults.
  FaultStage(const SignalMapping& mapping, std::chrono::nanoseconds step, const FaultSchedule* schedule);

  // At a tick boundary, `now` being the next tick to run. A spec without start starts at `now`.
  // Returns "" and sets `name` (the spec's, or fault-N), or an error (nothing changed).
  std::string add(FaultSpec spec, std::uint64_t now, std::string& name);
  // Ends the fault named `name` before tick `now` (frames it delayed still go out). "" or an error.
  std::string clear(std::string_view name, std::uint64_t now);
  // Ends every fault acting at or after `now`; returns how many.
  std::size_t clear_all(std::uint64_t now);
  // Frames a tick may add to the scheduler's (delayed frames, error frames, floods).
  std::size_t extra_frame_capacity() const noexcept;
  const std::uint8_t* filtered_outputs() const noexcept { return filtered_.data(); }

  void begin_tick(std::uint64_t tick) noexcept;
  bool ignores(const can::TimedFrame& frame) noexcept { return ignoring_ && ignored(frame); }
  // Before the scheduler encodes: the signal delays take this tick's values.
  void sample(std::uint64_t tick, const SourceContext& context) noexcept;
  double filter(std::size_t output, std::uint32_t signal_index, std::uint64_t tick, double value) noexcept override;
  void process_outputs(std::uint64_t tick, std::vector<can::TimedFrame>& frames) noexcept;

  bool empty() const noexcept { return faults_.empty() && retired_.empty(); }
  // The faults of the run so far: the latest max_listed_finished_faults finished ones, then those
  // acting or waiting.
  std::vector<FaultStatus> status() const;
  // The finished faults before those.
  const UnlistedFaults& unlisted() const noexcept { return unlisted_; }
  std::uint64_t seed() const noexcept { return seed_; }

 private:
  struct Delayed {
    can::TimedFrame frame;
    std::uint64_t due = 0;
  };
  struct Fault {
    FaultSpec spec;
    FaultTarget target = FaultTarget::signal;
    std::uint64_t start = 0;
    std::uint64_t end = open_end;
    std::uint64_t number = 0;  // in the order faults entered the run: keys its random numbers
    bool active = false;       // in this tick
    bool cleared = false;
    std::uint64_t affected = 0;
    std::uint64_t seen = 0;  // drop: frames of the message within the window; bus: frames added
    bool held = false;       // stuck_last, freeze_counter: the value is taken
    double held_value = 0.0;
    std::uint64_t held_raw = 0;
    const OutputSignalMapping* mapped = nullptr;  // signal_delay
    std::vector<double> history;                  // signal_delay: ring of ticks + 1 values
    std::uint64_t sampled_to = 0;                 // the next tick to sample
    std::vector<Delayed> queue;                   // message_delay: ring
    std::size_t queue_head = 0;
    std::size_t queue_size = 0;
    Frame previous;  // repeat: the message's last frame before the window
    bool has_previous = false;
  };

  bool ignored(const can::TimedFrame& frame) noexcept;
  void apply_message_faults(std::size_t output, std::uint64_t tick, can::TimedFrame& frame, bool& keep) noexcept;
  std::size_t output_of(const can::TimedFrame& frame) const noexcept;
  void update_filters();
  void retire_finished(std::uint64_t now);
  static FaultStatus status_of(const Fault& fault);

  const SignalMapping& mapping_;
  std::chrono::nanoseconds step_;
  std::uint64_t seed_ = 1;
  std::uint64_t entered_ = 0;        // faults that entered the run
  std::vector<Fault> faults_;        // capacity max_faults
  std::deque<FaultStatus> retired_;  // at most max_listed_finished_faults
  UnlistedFaults unlisted_;
  std::vector<std::uint8_t> filtered_;  // per output: signal faults on it
  // Indices into faults_ (rebuilt by update_filters(), capacities reserved at construction): the
  // faults on each output, the message delays, the bus faults. The per-frame and per-signal paths
  // walk these, not every fault.
  std::vector<std::vector<std::uint8_t>> on_output_;
  std::vector<std::uint8_t> delays_;
  std::vector<std::uint8_t> bus_faults_;
  // Per tick, from begin_tick(), recomputed only at the next tick a fault starts or ends.
  std::uint64_t next_change_ = 0;
  bool ignoring_ = false;
  bool messages_ = false;  // a message fault or a repeat's tracking
  bool buses_ = false;
  std::size_t delayed_ = 0;  // frames held by message delays
};

}  // namespace hilemu::hil::faults
