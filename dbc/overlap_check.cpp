// Only pairs whose bit spans overlap are visited (a sweep over the spans sorted by first bit), and
// each such pair is decided at the one multiplexer where the two chains part, found by binary
// lifting.

#include "dbc/overlap_check.hpp"

#include <algorithm>
#include <bit>
#include <cstddef>
#include <optional>
#include <utility>

namespace hilemu::dbc::detail {
namespace {

bool disjoint(std::span<const MultiplexRange> a, std::span<const MultiplexRange> b) {
  for (const MultiplexRange& x : a) {
    for (const MultiplexRange& y : b) {
      if (x.first <= y.last && y.first <= x.last) return false;
    }
  }
  return true;
}

// The multiplexers of one message as a forest: a signal's parent is its multiplexer. Two signals
// exclude each other when a multiplexer both depend on selects them by disjoint values. Only where
// their chains part can the selecting values differ; above that point both chains run through the
// same signals, whose selections exclude anything only when empty.
class MultiplexForest {
 public:
  explicit MultiplexForest(std::span<const OverlapCandidate> signals) : signals_(signals) {
    const std::size_t count = signals.size();
    depth_.assign(count, 0);
    root_.assign(count, 0);
    empty_above_.assign(count, 0);
    std::vector<char> done(count, 0);
    std::vector<std::uint32_t> path;
    // Each signal is resolved once, after its multiplexer.
    for (std::uint32_t start = 0; start < count; ++start) {
      std::uint32_t current = start;
      while (done[current] == 0 && parent(current)) {
        path.push_back(current);
        current = *parent(current);
      }
      if (done[current] == 0) {
        root_[current] = current;
        done[current] = 1;
      }
      for (; !path.empty(); path.pop_back()) {
        const std::uint32_t child = path.back();
        const std::uint32_t above = *parent(child);
        depth_[child] = depth_[above] + 1;
        root_[child] = root_[above];
        empty_above_[child] = static_cast<char>(empty_above_[above] != 0 || signals_[child].selection.empty());
        done[child] = 1;
      }
    }
    const std::uint32_t deepest = count == 0 ? 0 : *std::max_element(depth_.begin(), depth_.end());
    levels_ = std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::bit_width(deepest)));
    up_.assign(static_cast<std::size_t>(levels_) * count, 0);
    for (std::uint32_t i = 0; i < count; ++i) up_[i] = parent(i).value_or(i);
    for (std::uint32_t level = 1; level < levels_; ++level) {
      for (std::size_t i = 0; i < count; ++i)
        up_[level * count + i] = up_[(level - 1) * count + up_[(level - 1) * count + i]];
    }
  }

  [[nodiscard]] bool exclusive(std::uint32_t a, std::uint32_t b) const {
    if (root_[a] != root_[b]) return false;
    if (depth_[a] > depth_[b]) std::swap(a, b);
    b = lift(b, depth_[b] - depth_[a]);
    if (a == b) return empty_above_[a] != 0;  // one selects the other, directly or not
    const std::size_t count = signals_.size();
    for (std::uint32_t level = levels_; level-- > 0;) {
      if (up_[level * count + a] != up_[level * count + b]) {
        a = up_[level * count + a];
        b = up_[level * count + b];
      }
    }
    return disjoint(signals_[a].selection, signals_[b].selection) || empty_above_[*parent(a)] != 0;
  }

 private:
  [[nodiscard]] std::optional<std::uint32_t> parent(std::uint32_t node) const {
    const std::int32_t multiplexer = signals_[node].multiplexer;
    if (multiplexer < 0) return std::nullopt;
    return static_cast<std::uint32_t>(multiplexer);
  }

  [[nodiscard]] std::uint32_t lift(std::uint32_t node, std::uint32_t steps) const {
    const std::size_t count = signals_.size();
    for (std::uint32_t level = 0; steps != 0; ++level, steps >>= 1U) {
      if ((steps & 1U) != 0) node = up_[level * count + node];
    }
    return node;
  }

  std::span<const OverlapCandidate> signals_;
  std::vector<std::uint32_t> depth_;
  std::vector<std::uint32_t> root_;
  std::vector<char> empty_above_;  // some selection on the way from the signal to its root is empty
  std::uint32_t levels_ = 1;
  std::vector<std::uint32_t> up_;  // up_[level * count + i]: the 2^level-th multiplexer above i (or the root)
};

void note_conflict(SignalOverlaps& later, std::uint32_t earlier) {
  const std::uint32_t filled = std::min(later.count, overlap_listed);
  ++later.count;
  std::uint32_t at = filled;
  while (at > 0 && later.earliest[at - 1] > earlier) --at;
  if (at == overlap_listed) return;
  for (std::uint32_t k = std::min(filled, overlap_listed - 1); k > at; --k) later.earliest[k] = later.earliest[k - 1];
  later.earliest[at] = earlier;
}

}  // namespace

OverlapReport find_overlaps(std::span<const OverlapCandidate> signals) {
  const std::size_t count = signals.size();
  OverlapReport report;
  report.signals.resize(count);
  std::vector<std::uint32_t> first_bit(count, 0);
  std::vector<std::uint32_t> last_bit(count, 0);
  std::vector<std::uint32_t> placed;
  placed.reserve(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    std::optional<std::uint32_t> first;
    std::uint32_t last = 0;
    for (std::uint32_t w = 0; w < 8; ++w) {
      const std::uint64_t word = signals[i].bits[w];
      if (word == 0) continue;
      if (!first) first = w * 64 + static_cast<std::uint32_t>(std::countr_zero(word));
      last = w * 64 + 63 - static_cast<std::uint32_t>(std::countl_zero(word));
    }
    if (!first) continue;
    first_bit[i] = *first;
    last_bit[i] = last;
    placed.push_back(i);
  }
  if (placed.size() < 2) return report;
  const MultiplexForest forest(signals);
  std::stable_sort(placed.begin(), placed.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return first_bit[a] < first_bit[b]; });
  for (std::size_t p = 0; p < placed.size(); ++p) {
    const std::uint32_t a = placed[p];
    for (std::size_t q = p + 1; q < placed.size() && first_bit[placed[q]] <= last_bit[a]; ++q) {
      const std::uint32_t b = placed[q];
      ++report.pairs_compared;
      bool overlap = false;
      for (std::size_t w = 0; w < 8 && !overlap; ++w) overlap = (signals[a].bits[w] & signals[b].bits[w]) != 0;
      if (!overlap || forest.exclusive(a, b)) continue;
      note_conflict(report.signals[std::max(a, b)], std::min(a, b));
    }
  }
  return report;
}

}  // namespace hilemu::dbc::detail
