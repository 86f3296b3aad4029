#pragma once
// A fixed-size log-linear histogram of non-negative integers (nanoseconds in this layer), in the
// spirit of HDR histograms: values below 256 are counted exactly; above, each power of two is split
// into 128 equal buckets, so any reported value is within 1/256 (0.39 %) of a value that was
// recorded. Values of 2^40 (about 18 minutes in ns) and more share the top bucket; min and max are
// exact whatever the range.
//
// Why this shape: recording is a few integer operations and two stores, with no allocation and no
// lock, so the loop can record every tick; memory is fixed (34 KiB), so it can be mlock'ed.
//
// Threading: one writer (the loop thread) calls record(); any number of other threads may call
// snapshot()/summary() at any time. Every count is a relaxed atomic, so nothing tears: a snapshot's
// counts are each a value that counter really had during the call, and all its figures (count,
// percentiles, mean) are computed from those same counts, so they agree with one another
// (p50 <= p90 <= ... <= max). Samples recorded while a snapshot is being taken may or may not be in it.
// Debian ships no C/C++ HDR histogram library (only Java and Go ones), hence this small one.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace hilemu::realtime {

struct HistogramSummary {
  std::uint64_t count = 0;
  std::uint64_t min = 0;  // exact
  std::uint64_t p50 = 0;  // nearest-rank percentiles, within 1/256 of a recorded value
  std::uint64_t p90 = 0;
  std::uint64_t p99 = 0;
  std::uint64_t p999 = 0;
  std::uint64_t max = 0;  // exact
  double mean = 0.0;      // from the bucket counts, within 1/256
};

class HistogramSnapshot;

class LogLinearHistogram {
 public:
  static constexpr unsigned precision_bits = 7;                                     // 2^7 buckets per power of two
  static constexpr std::uint64_t exact_below = std::uint64_t{2} << precision_bits;  // 256
  static constexpr unsigned range_bits = 40;  // values >= 2^40 land in the top bucket
  static constexpr std::size_t bucket_count =
      exact_below + (range_bits - precision_bits - 1) * (std::size_t{1} << precision_bits);

  static std::size_t bucket_index(std::uint64_t value) noexcept;
  static std::uint64_t bucket_lower_bound(std::size_t index) noexcept;
  static std::uint64_t bucket_width(std::size_t index) noexcept;

  // Writer side: the single recording thread only.
  void record(std::uint64_t value) noexcept;

  // Reader side: any thread, any time.
  HistogramSnapshot snapshot() const noexcept;
  HistogramSummary summary() const noexcept;

 private:
  std::array<std::atomic<std::uint64_t>, bucket_count> counts_{};
  std::atomic<std::uint64_t> min_{std::numeric_limits<std::uint64_t>::max()};
  std::atomic<std::uint64_t> max_{0};

  static_assert(std::atomic<std::uint64_t>::is_always_lock_free, "histogram counters must be lock-free atomics");
};

// A plain copy of a histogram's counts, to query at leisure (percentiles at any quantile).
class HistogramSnapshot {
 public:
  std::uint64_t count() const noexcept { return count_; }
  std::uint64_t min() const noexcept { return count_ == 0 ? 0 : min_; }
  std::uint64_t max() const noexcept { return max_; }
  std::uint64_t bucket_count_at(std::size_t index) const noexcept { return counts_[index]; }

  // Nearest-rank quantile: the value of rank ceil(quantile * count) in sorted order, reported as
  // its bucket's midpoint (unbiased, unlike a bucket bound) clamped to [min, max]; in the open top
  // bucket, as the max. quantile is clamped to [0, 1]; 0 when empty.
  std::uint64_t value_at_quantile(double quantile) const noexcept;
  double mean() const noexcept;
  HistogramSummary summary() const noexcept;

 private:
  friend class LogLinearHistogram;
  std::uint64_t representative_value(std::size_t index) const noexcept;

  std::array<std::uint64_t, LogLinearHistogram::bucket_count> counts_{};
  std::uint64_t count_ = 0;
  std::uint64_t min_ = 0;
  std::uint64_t max_ = 0;
};

}  // namespace hilemu::realtime
