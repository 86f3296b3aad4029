#include "realtime/histogram.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace hilemu::realtime {

namespace {

constexpr std::uint64_t sub_buckets = std::uint64_t{1} << LogLinearHistogram::precision_bits;

// Nearest-rank rank for a quantile; the tiny relative slack keeps q*n that should be an integer
// (0.999 * 1000) from rounding up to the next rank through binary floating point.
std::uint64_t rank_for_quantile(double quantile, std::uint64_t count) noexcept {
  const double clamped = std::clamp(quantile, 0.0, 1.0);
  const double exact = clamped * static_cast<double>(count);
  const auto rank = static_cast<std::uint64_t>(std::ceil(exact - exact * 1e-12));
  return std::clamp<std::uint64_t>(rank, 1, count);
}

}  // namespace

std::size_t LogLinearHistogram::bucket_index(std::uint64_t value) noexcept {
  if (value < exact_below) {
    return static_cast<std::size_t>(value);
  }
  const unsigned exponent = static_cast<unsigned>(std::bit_width(value)) - 1;  // >= precision_bits + 1
  if (exponent >= range_bits) {
    return bucket_count - 1;
  }
  const unsigned shift = exponent - precision_bits;                 // keeps the top precision_bits + 1 bits
  const std::uint64_t sub_bucket = (value >> shift) - sub_buckets;  // 0 .. sub_buckets - 1
  return static_cast<std::size_t>(exact_below + (exponent - precision_bits - 1) * sub_buckets + sub_bucket);
}

std::uint64_t LogLinearHistogram::bucket_lower_bound(std::size_t index) noexcept {
  if (index < exact_below) {
    return index;
  }
  const std::uint64_t offset = index - exact_below;
  const unsigned shift = static_cast<unsigned>(offset / sub_buckets) + 1;
  return (sub_buckets + offset % sub_buckets) << shift;
}

std::uint64_t LogLinearHistogram::bucket_width(std::size_t index) noexcept {
  if (index < exact_below) {
    return 1;
  }
  const unsigned shift = static_cast<unsigned>((index - exact_below) / sub_buckets) + 1;
  return std::uint64_t{1} << shift;
}

void LogLinearHistogram::record(std::uint64_t value) noexcept {
  // Single writer: plain load + store (no read-modify-write instruction needed). min/max are
  // stored before the bucket with release, so a reader that sees the count also sees the extreme.
  if (value < min_.load(std::memory_order_relaxed)) {
    min_.store(value, std::memory_order_relaxed);
  }
  if (value > max_.load(std::memory_order_relaxed)) {
    max_.store(value, std::memory_order_relaxed);
  }
  auto& bucket = counts_[bucket_index(value)];
  bucket.store(bucket.load(std::memory_order_relaxed) + 1, std::memory_order_release);
}

HistogramSnapshot LogLinearHistogram::snapshot() const noexcept {
  HistogramSnapshot snapshot;
  std::uint64_t count = 0;
  for (std::size_t index = 0; index < bucket_count; ++index) {
    const std::uint64_t bucket = counts_[index].load(std::memory_order_acquire);
    snapshot.counts_[index] = bucket;
    count += bucket;
  }
  snapshot.count_ = count;
  if (count > 0) {
    // Read after the buckets: covers every counted sample (possibly a few newer ones too).
    snapshot.min_ = min_.load(std::memory_order_relaxed);
    snapshot.max_ = max_.load(std::memory_order_relaxed);
  }
  return snapshot;
}

HistogramSummary LogLinearHistogram::summary() const noexcept { return snapshot().summary(); }

std::uint64_t HistogramSnapshot::representative_value(std::size_t index) const noexcept {
  if (index == LogLinearHistogram::bucket_count - 1) {
    return max_;  // the top bucket is open-ended: its only exact figure is the max
  }
  const std::uint64_t midpoint =
      LogLinearHistogram::bucket_lower_bound(index) + (LogLinearHistogram::bucket_width(index) - 1) / 2;
  return std::clamp(midpoint, min_, max_);
}

std::uint64_t HistogramSnapshot::value_at_quantile(double quantile) const noexcept {
  if (count_ == 0) {
    return 0;
  }
  if (quantile >= 1.0) {
    return max_;
  }
  const std::uint64_t rank = rank_for_quantile(quantile, count_);
  if (rank == 1) {
    return min_;
  }
  std::uint64_t cumulative = 0;
  for (std::size_t index = 0; index < counts_.size(); ++index) {
    cumulative += counts_[index];
    if (cumulative >= rank) {
      return representative_value(index);
    }
  }
  return max_;
}

double HistogramSnapshot::mean() const noexcept {
  if (count_ == 0) {
    return 0.0;
  }
  long double sum = 0.0L;
  for (std::size_t index = 0; index < counts_.size(); ++index) {
    if (counts_[index] != 0) {
      sum += static_cast<long double>(counts_[index]) * static_cast<long double>(representative_value(index));
    }
  }
  return static_cast<double>(sum / static_cast<long double>(count_));
}

HistogramSummary HistogramSnapshot::summary() const noexcept {
  HistogramSummary summary;
  summary.count = count_;
  if (count_ == 0) {
    return summary;
  }
  summary.min = min_;
  summary.p50 = value_at_quantile(0.50);
  summary.p90 = value_at_quantile(0.90);
  summary.p99 = value_at_quantile(0.99);
  summary.p999 = value_at_quantile(0.999);
  summary.max = max_;
  summary.mean = mean();
  return summary;
}

}  // namespace hilemu::realtime
