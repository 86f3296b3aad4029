#include "hil/live/timing_window.hpp"

#include <algorithm>

namespace hilemu::hil {

WindowFigures window_figures(const realtime::HistogramSnapshot& earlier,
                             const realtime::HistogramSnapshot& later) noexcept {
  using Histogram = realtime::LogLinearHistogram;
  const auto count_in_window = [&](std::size_t bucket) {
    const std::uint64_t now = later.bucket_count_at(bucket);
    const std::uint64_t before = earlier.bucket_count_at(bucket);
    return now > before ? now - before : 0;
  };
  WindowFigures figures;
  std::size_t highest = 0;
  for (std::size_t bucket = 0; bucket < Histogram::bucket_count; ++bucket) {
    const std::uint64_t count = count_in_window(bucket);
    if (count == 0) continue;
    figures.samples += count;
    highest = bucket;
  }
  if (figures.samples == 0) return figures;
  const std::uint64_t rank = (figures.samples * 99 + 99) / 100;  // nearest rank, ceil(0.99 n)
  std::uint64_t seen = 0;
  for (std::size_t bucket = 0; bucket < Histogram::bucket_count; ++bucket) {
    seen += count_in_window(bucket);
    if (seen >= rank) {
      figures.p99 = Histogram::bucket_lower_bound(bucket) + Histogram::bucket_width(bucket) / 2;
      break;
    }
  }
  figures.max = Histogram::bucket_lower_bound(highest) + Histogram::bucket_width(highest) - 1;
  figures.max = std::min(figures.max, later.max());
  figures.p99 = std::min(figures.p99, figures.max);
  return figures;
}

}  // namespace hilemu::hil
