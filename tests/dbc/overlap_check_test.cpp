// The overlap check (dbc/overlap_check.hpp): which pairs conflict, and that the work it does on a
// long multiplexer chain follows the overlapping pairs, not the square or fourth power of the
// signal count (issue 10, point 5). The work is asserted by counting compared pairs rather than by
// timing the test, so that a loaded machine cannot make it flaky.

#include <gtest/gtest.h>

#include <cstddef>
#include <string>
#include <vector>

#include "dbc/bit_layout.hpp"
#include "dbc/overlap_check.hpp"
#include "tests/dbc/chained_multiplex_dbc.hpp"
#include "tests/dbc/test_support.hpp"

namespace hilemu::dbc {
namespace {

using detail::find_overlaps;
using detail::OverlapCandidate;

OverlapCandidate at(std::uint32_t start, std::uint32_t length, std::int32_t multiplexer = -1,
                    std::span<const MultiplexRange> selection = {}) {
  OverlapCandidate candidate;
  BitLayout::make(start, length, ByteOrder::little_endian).mark(candidate.bits);
  candidate.multiplexer = multiplexer;
  candidate.selection = selection;
  return candidate;
}

constexpr MultiplexRange zero[] = {{0, 0}};
constexpr MultiplexRange one[] = {{1, 1}};
constexpr MultiplexRange zero_to_two[] = {{0, 2}};

TEST(OverlapCheck, CousinsUnderDifferentValuesDoNotConflictAncestorsDo) {
  // 0: switch; 1, 2: sub-switches for values 0 and 1; 3 under 1, 4 under 2 (cousins, same bits).
  const std::vector<OverlapCandidate> signals = {at(0, 2), at(8, 2, 0, zero), at(16, 2, 0, one), at(24, 8, 1, zero),
                                                 at(24, 8, 2, zero)};
  EXPECT_EQ(find_overlaps(signals).signals[4].count, 0U);
  // Signal 4 moved onto its multiplexer's bits (present whenever 4 is) and its uncle's (never with it).
  const std::vector<OverlapCandidate> on_ancestor = {at(0, 2), at(8, 2, 0, zero), at(16, 2, 0, one), at(24, 8, 1, zero),
                                                     at(8, 10, 2, zero)};
  const auto report = find_overlaps(on_ancestor);
  EXPECT_EQ(report.signals[4].count, 1U);
  EXPECT_EQ(report.signals[4].earliest[0], 2U);
  EXPECT_EQ(report.signals[3].count, 0U);
}

TEST(OverlapCheck, OverlappingSelectionsAndSeparateMultiplexersConflict) {
  const std::vector<OverlapCandidate> signals = {at(0, 4),  at(8, 8, 0, zero_to_two), at(8, 8, 0, one),
                                                 at(40, 4), at(48, 8, 3, zero),       at(48, 8, 0, one)};
  const auto report = find_overlaps(signals);
  EXPECT_EQ(report.signals[2].count, 1U) << "values 0-2 and 1 can be on the bus together";
  EXPECT_EQ(report.signals[5].count, 1U) << "selected by different multiplexers";
  EXPECT_EQ(report.signals[5].earliest[0], 4U);
}

TEST(OverlapCheck, NamesTheFirstEarlierSignalsInFileOrderAndCountsTheRest) {
  // Later signals start at lower bits, so the sweep meets the pairs out of file order.
  std::vector<OverlapCandidate> signals;
  for (std::uint32_t i = 0; i < 7; ++i) signals.push_back(at(30 - 2 * i, 2 * i + 2));
  signals.push_back(at(0, 40));
  const auto report = find_overlaps(signals);
  ASSERT_EQ(report.signals[7].count, 7U);
  EXPECT_EQ(report.signals[7].earliest, (std::array<std::uint32_t, 4>{0, 1, 2, 3}));
  EXPECT_EQ(report.signals[0].count, 0U);
}

// 5000 chained multiplexed signals took the old check about 11 s (12.5 million pairs, each
// comparing two chains thousands of signals long); now only the pairs sharing a bit are compared.
TEST(OverlapCheck, LongMultiplexerChainLoadsWithWorkProportionalToTheOverlappingPairs) {
  constexpr std::size_t n = 5000;
  const LoadResult result = test::load_text(test::chained_multiplex_dbc(n));
  ASSERT_TRUE(result.ok()) << test::describe(result);
  const Message& message = result.database->messages().front();
  ASSERT_EQ(message.signals().size(), n);

  // Levels 512..2499 have two signals each, level 2500 only X2500.
  EXPECT_EQ(test::count(result, DiagnosticCode::overlapping_signals), 2 * (2500 - 512) + 1);
  const Diagnostic& last = result.diagnostics.back();
  EXPECT_EQ(last.location.line, 2 * 2500 + 2U);
  EXPECT_EQ(last.message,
            "signal 'X2500' overlaps 'X452' (line 906), 'X964' (line 1930), 'X1476' (line 2954), 'X1988' (line 3978) "
            "in message 'CHAIN'");

  std::vector<OverlapCandidate> candidates;
  std::vector<std::size_t> on_bit(test::chain_bits, 0);
  for (const Signal& signal : message.signals()) {
    OverlapCandidate candidate = at(signal.start_bit(), signal.length());
    candidate.multiplexer = signal.multiplexer_index() ? static_cast<std::int32_t>(*signal.multiplexer_index()) : -1;
    candidate.selection = signal.multiplexer_values();
    candidates.push_back(candidate);
    ++on_bit[signal.start_bit()];
  }
  std::uint64_t sharing_a_bit = 0;
  for (const std::size_t k : on_bit) sharing_a_bit += k * (k - 1) / 2;
  const auto report = find_overlaps(candidates);
  EXPECT_EQ(report.pairs_compared, sharing_a_bit);
  EXPECT_LT(report.pairs_compared, 5 * n) << "all pairs would be " << n * (n - 1) / 2;
}

}  // namespace
}  // namespace hilemu::dbc
