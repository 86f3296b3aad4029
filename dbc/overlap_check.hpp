#pragma once
// The check behind the `overlapping_signals` warning, apart from the parser so that its cost can
// be tested: two signals of a message conflict when their bits overlap and some frame can carry
// both, i.e. unless a multiplexer both depend on selects them by disjoint values. The cost is
// O(n log n) plus O(log n) per pair of signals whose bit spans overlap, independent of how long
// the multiplexer chains are (it once compared every pair's whole chains: O(n^4), issue 10).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "dbc/signal.hpp"

namespace hilemu::dbc::detail {

// The overlap warning names this many of the earlier signals, then says how many more.
inline constexpr std::uint32_t overlap_listed = 4;

// One signal as the check sees it.
struct OverlapCandidate {
  std::array<std::uint64_t, 8> bits{};        // payload bits it occupies (BitLayout::mark); none: never overlaps
  std::int32_t multiplexer = -1;              // index of its multiplexer in the message, -1 for none (no cycles)
  std::span<const MultiplexRange> selection;  // the multiplexer values that select it
};

struct SignalOverlaps {
  std::uint32_t count = 0;                               // earlier signals it conflicts with
  std::array<std::uint32_t, overlap_listed> earliest{};  // the first min(count, overlap_listed) of them, ascending
};

struct OverlapReport {
  std::vector<SignalOverlaps> signals;  // one per candidate, in order
  std::uint64_t pairs_compared = 0;     // pairs whose bits were compared: the work done, for tests
};

OverlapReport find_overlaps(std::span<const OverlapCandidate> signals);

}  // namespace hilemu::dbc::detail
