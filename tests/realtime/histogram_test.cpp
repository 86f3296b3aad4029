// The histogram must report percentiles a HIL user can trust: within the advertised 1/256 of the
// true order statistic of the recorded data, exact min and max, and never a torn or inconsistent
// figure while the loop thread is recording.

#include "realtime/histogram.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <random>
#include <thread>
#include <vector>

namespace hilemu::realtime {
namespace {

using Histogram = LogLinearHistogram;

std::uint64_t absolute_difference(std::uint64_t a, std::uint64_t b) { return a > b ? a - b : b - a; }

// Nearest rank ceil(numerator / denominator * n), in integers: independent of the floating-point
// rank computation inside the histogram.
std::uint64_t nearest_rank(std::uint64_t numerator, std::uint64_t denominator, std::uint64_t n) {
  return std::max<std::uint64_t>(1, (numerator * n + denominator - 1) / denominator);
}

TEST(LogLinearHistogram, BucketsTileTheRangeWithoutGapsOrOverlap) {
  for (std::size_t index = 0; index + 1 < Histogram::bucket_count; ++index) {
    const std::uint64_t lower = Histogram::bucket_lower_bound(index);
    const std::uint64_t width = Histogram::bucket_width(index);
    ASSERT_EQ(Histogram::bucket_lower_bound(index + 1), lower + width) << "bucket " << index;
    ASSERT_EQ(Histogram::bucket_index(lower), index);
    ASSERT_EQ(Histogram::bucket_index(lower + width - 1), index);
  }
  EXPECT_EQ(
      Histogram::bucket_lower_bound(Histogram::bucket_count - 1) + Histogram::bucket_width(Histogram::bucket_count - 1),
      std::uint64_t{1} << Histogram::range_bits);
}

TEST(LogLinearHistogram, BucketWidthIsAtMostOne128thOfItsValues) {
  // The precision promise: half a bucket (the midpoint's worst error) is at most value / 256.
  for (std::size_t index = Histogram::exact_below; index < Histogram::bucket_count; ++index) {
    ASSERT_LE(Histogram::bucket_width(index) * 128, Histogram::bucket_lower_bound(index)) << "bucket " << index;
  }
}

TEST(LogLinearHistogram, SmallValuesAreExact) {
  Histogram histogram;
  for (std::uint64_t value = 0; value < 200; ++value) {
    histogram.record(value);
  }
  const HistogramSnapshot snapshot = histogram.snapshot();
  EXPECT_EQ(snapshot.count(), 200u);
  EXPECT_EQ(snapshot.value_at_quantile(0.5), 99u);    // rank 100
  EXPECT_EQ(snapshot.value_at_quantile(0.99), 197u);  // rank 198
  EXPECT_EQ(snapshot.value_at_quantile(0.0), 0u);
  EXPECT_EQ(snapshot.value_at_quantile(1.0), 199u);
  EXPECT_DOUBLE_EQ(snapshot.mean(), 99.5);
}

TEST(LogLinearHistogram, EmptyHistogramSummarisesToZeros) {
  const HistogramSummary summary = Histogram{}.summary();
  EXPECT_EQ(summary.count, 0u);
  EXPECT_EQ(summary.min, 0u);
  EXPECT_EQ(summary.p99, 0u);
  EXPECT_EQ(summary.max, 0u);
  EXPECT_EQ(summary.mean, 0.0);
}

void expect_percentiles_match_sorted_data(std::vector<std::uint64_t> values) {
  Histogram histogram;
  for (const std::uint64_t value : values) {
    histogram.record(value);
  }
  std::sort(values.begin(), values.end());
  const HistogramSnapshot snapshot = histogram.snapshot();
  const std::uint64_t n = values.size();
  ASSERT_EQ(snapshot.count(), n);
  EXPECT_EQ(snapshot.min(), values.front());
  EXPECT_EQ(snapshot.max(), values.back());

  struct Quantile {
    std::uint64_t numerator;
    std::uint64_t denominator;
  };
  for (const Quantile q : {Quantile{1, 1000}, Quantile{1, 2}, Quantile{9, 10}, Quantile{99, 100}, Quantile{999, 1000},
                           Quantile{9999, 10000}}) {
    const std::uint64_t exact = values[nearest_rank(q.numerator, q.denominator, n) - 1];
    const std::uint64_t reported =
        snapshot.value_at_quantile(static_cast<double>(q.numerator) / static_cast<double>(q.denominator));
    EXPECT_LE(absolute_difference(reported, exact), exact / 256)
        << "quantile " << q.numerator << "/" << q.denominator << ": exact " << exact << " reported " << reported;
  }
  long double sum = 0;
  for (const std::uint64_t value : values) {
    sum += static_cast<long double>(value);
  }
  const double exact_mean = static_cast<double>(sum / static_cast<long double>(n));
  EXPECT_NEAR(snapshot.mean(), exact_mean, exact_mean / 256);
}

TEST(LogLinearHistogram, PercentilesOfLatencyLikeDataAreWithinPrecisionOfSortedData) {
  // A wake-up latency shape: ~40 us floor, exponential body, rare multi-millisecond stalls.
  std::mt19937_64 generator(4);
  std::exponential_distribution<double> body(1.0 / 8'000.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::uint64_t> values;
  for (int i = 0; i < 200'000; ++i) {
    double latency = 35'000.0 + body(generator);
    if (unit(generator) < 0.001) {
      latency += 10'000'000.0 * unit(generator);
    }
    values.push_back(static_cast<std::uint64_t>(latency));
  }
  expect_percentiles_match_sorted_data(std::move(values));
}

TEST(LogLinearHistogram, PercentilesOverNineDecadesAreWithinPrecisionOfSortedData) {
  std::mt19937_64 generator(7);
  std::uniform_real_distribution<double> exponent(0.0, 9.0);
  std::vector<std::uint64_t> values;
  for (int i = 0; i < 100'000; ++i) {
    values.push_back(static_cast<std::uint64_t>(std::pow(10.0, exponent(generator))));
  }
  expect_percentiles_match_sorted_data(std::move(values));
}

TEST(LogLinearHistogram, ValuesBeyondTheRangeKeepAnExactMax) {
  Histogram histogram;
  const std::uint64_t huge = std::uint64_t{1} << 45;  // ~9.8 hours in ns
  histogram.record(1'000);
  histogram.record(huge);
  const HistogramSummary summary = histogram.summary();
  EXPECT_EQ(summary.max, huge);
  EXPECT_EQ(summary.p99, huge);  // the open-ended top bucket reports the exact max
  EXPECT_EQ(summary.min, 1'000u);
}

TEST(LogLinearHistogram, ConcurrentSnapshotsAreConsistentWhileTheWriterRecords) {
  // One writer (the loop thread) records 1, 2, 3, ...; readers snapshot meanwhile. Every snapshot
  // must contain at least what was recorded before it started, never shrink, and have ordered
  // percentiles inside the recorded range.
  constexpr std::uint64_t sample_count = 400'000;
  Histogram histogram;
  std::atomic<std::uint64_t> recorded{0};
  std::atomic<bool> writer_done{false};

  std::thread writer([&] {
    for (std::uint64_t value = 1; value <= sample_count; ++value) {
      histogram.record(value);
      recorded.store(value, std::memory_order_release);
    }
    writer_done.store(true, std::memory_order_release);
  });

  std::atomic<int> failures{0};
  std::atomic<std::uint64_t> snapshots_taken{0};
  auto reader = [&] {
    std::uint64_t previous_count = 0;
    while (!writer_done.load(std::memory_order_acquire)) {
      const std::uint64_t recorded_before = recorded.load(std::memory_order_acquire);
      const HistogramSummary summary = histogram.summary();
      const bool consistent =
          summary.count >= recorded_before && summary.count >= previous_count && summary.count <= sample_count &&
          (summary.count == 0 || (summary.min == 1 && summary.min <= summary.p50 && summary.p50 <= summary.p90 &&
                                  summary.p90 <= summary.p99 && summary.p99 <= summary.p999 &&
                                  summary.p999 <= summary.max && summary.max <= sample_count));
      if (!consistent) {
        failures.fetch_add(1);
      }
      previous_count = summary.count;
      snapshots_taken.fetch_add(1);
    }
  };
  std::thread reader_one(reader);
  std::thread reader_two(reader);
  writer.join();
  reader_one.join();
  reader_two.join();

  EXPECT_EQ(failures.load(), 0);
  const HistogramSummary final_summary = histogram.summary();
  EXPECT_EQ(final_summary.count, sample_count);
  EXPECT_EQ(final_summary.max, sample_count);
  EXPECT_LE(absolute_difference(final_summary.p50, sample_count / 2), sample_count / 2 / 256);
  RecordProperty("snapshots_taken", static_cast<int>(snapshots_taken.load()));
}

}  // namespace
}  // namespace hilemu::realtime
