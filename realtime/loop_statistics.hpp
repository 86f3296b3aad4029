#pragma once
// What the loop measured, tick by tick:
//   wake-up latency  ticks that slept: wake time - deadline, the kernel's timer latency (what
//                    cyclictest measures, so the two compare directly);
//   start latency    every tick: callback start - deadline, including ticks run late after an
//                    overrun without sleeping (what the ECU under test sees);
//   compute time     the callback's duration;
// and how many ticks overran their step and how many were skipped.
//
// Threading: the loop thread is the only writer (the record_* functions); summary() may be called
// from any thread at any time (e.g. the application's 100 ms status frame, or a monitor thread)
// without locks and without disturbing the loop. See histogram.hpp for what "consistent" means: each
// figure is a real value from the call's duration; counters of different kinds may differ by the
// few ticks the loop ran while the summary was being taken.

#include <atomic>
#include <cstdint>
#include <string>

#include "realtime/clock.hpp"
#include "realtime/histogram.hpp"

namespace hilemu::realtime {

struct TimingSummary {
  std::uint64_t ticks = 0;          // ticks whose callback ran
  std::uint64_t overruns = 0;       // ticks that ended after the next tick's deadline
  std::uint64_t skipped_ticks = 0;  // grid slots never run (see OverrunPolicy)
  HistogramSummary wake_latency;    // ns, ticks that slept: wake time - deadline
  HistogramSummary start_latency;   // ns, every tick: callback start - deadline
  HistogramSummary compute_time;    // ns: callback duration
};

class LoopStatistics {
 public:
  // Writer side (the loop thread).
  // slept: the tick waited for its deadline (its start latency is then a wake-up latency).
  void record_tick(bool slept, Nanoseconds start_latency, Nanoseconds compute_time) noexcept;
  void record_overrun() noexcept;
  void record_skipped(std::uint64_t ticks) noexcept;

  // Reader side (any thread).
  TimingSummary summary() const noexcept;
  const LogLinearHistogram& wake_latency() const noexcept { return wake_latency_; }
  const LogLinearHistogram& start_latency() const noexcept { return start_latency_; }
  const LogLinearHistogram& compute_time() const noexcept { return compute_time_; }

 private:
  LogLinearHistogram wake_latency_;
  LogLinearHistogram start_latency_;
  LogLinearHistogram compute_time_;
  std::atomic<std::uint64_t> ticks_{0};
  std::atomic<std::uint64_t> overruns_{0};
  std::atomic<std::uint64_t> skipped_ticks_{0};
};

// The exit summary, several lines of text in microseconds, e.g.
//   ticks 60000, overruns 0, skipped 0
//   wake-up latency us: min 28.1 p50 41.0 p90 48.2 p99 71.3 p99.9 140.2 max 912.0 mean 42.3
//   start latency us:   min 28.1 ...
//   compute time us:    min 1.2 ...
std::string format_timing_summary(const TimingSummary& summary);

}  // namespace hilemu::realtime
