#pragma once
// Wake-up latency over a recent window for the status frame: the loop's histograms count since
// start, but an ECU engineer watching the status frame wants to know how the loop does now. The
// window's figures come from the difference of two snapshots of the cumulative histogram (taken
// one window apart), so the loop itself records nothing extra.

#include <cstdint>

#include "realtime/histogram.hpp"

namespace hilemu::hil {

struct WindowFigures {
  std::uint64_t samples = 0;
  std::uint64_t p99 = 0;  // ns, the bucket's midpoint (within 0.4 %), at most the overall max
  std::uint64_t max = 0;  // ns, upper edge of the highest bucket used, at most the overall max
};

WindowFigures window_figures(const realtime::HistogramSnapshot& earlier,
                             const realtime::HistogramSnapshot& later) noexcept;

}  // namespace hilemu::hil
