#include "realtime/loop_statistics.hpp"

#include <cstdio>

namespace hilemu::realtime {

namespace {

std::uint64_t non_negative(Nanoseconds duration) noexcept {
  return duration.count() < 0 ? 0 : static_cast<std::uint64_t>(duration.count());
}

void increment(std::atomic<std::uint64_t>& counter, std::uint64_t amount) noexcept {
  counter.store(counter.load(std::memory_order_relaxed) + amount, std::memory_order_relaxed);
}

std::string format_histogram(const char* label, const HistogramSummary& histogram) {
  char line[256];
  const auto us = [](std::uint64_t nanoseconds) { return static_cast<double>(nanoseconds) / 1000.0; };
  std::snprintf(line, sizeof line, "%s min %.1f p50 %.1f p90 %.1f p99 %.1f p99.9 %.1f max %.1f mean %.1f\n", label,
                us(histogram.min), us(histogram.p50), us(histogram.p90), us(histogram.p99), us(histogram.p999),
                us(histogram.max), histogram.mean / 1000.0);
  return line;
}

}  // namespace

void LoopStatistics::record_tick(bool slept, Nanoseconds start_latency, Nanoseconds compute_time) noexcept {
  const std::uint64_t latency = non_negative(start_latency);
  if (slept) {
    wake_latency_.record(latency);
  }
  start_latency_.record(latency);
  compute_time_.record(non_negative(compute_time));
  increment(ticks_, 1);
}

void LoopStatistics::record_overrun() noexcept { increment(overruns_, 1); }

void LoopStatistics::record_skipped(std::uint64_t ticks) noexcept { increment(skipped_ticks_, ticks); }

TimingSummary LoopStatistics::summary() const noexcept {
  TimingSummary summary;
  summary.ticks = ticks_.load(std::memory_order_relaxed);
  summary.overruns = overruns_.load(std::memory_order_relaxed);
  summary.skipped_ticks = skipped_ticks_.load(std::memory_order_relaxed);
  summary.wake_latency = wake_latency_.summary();
  summary.start_latency = start_latency_.summary();
  summary.compute_time = compute_time_.summary();
  return summary;
}

std::string format_timing_summary(const TimingSummary& summary) {
  char line[128];
  std::snprintf(line, sizeof line, "ticks %llu, overruns %llu, skipped %llu\n",
                static_cast<unsigned long long>(summary.ticks), static_cast<unsigned long long>(summary.overruns),
                static_cast<unsigned long long>(summary.skipped_ticks));
  return line + format_histogram("wake-up latency us:", summary.wake_latency) +
         format_histogram("start latency us:  ", summary.start_latency) +
         format_histogram("compute time us:   ", summary.compute_time);
}

}  // namespace hilemu::realtime
