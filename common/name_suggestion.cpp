#include "common/name_suggestion.hpp"

#include <algorithm>
#include <numeric>

namespace hilemu::common {
namespace {

char fold(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

bool starts_with_folded(std::string_view text, std::string_view prefix) {
  if (prefix.size() > text.size()) return false;
  return std::equal(prefix.begin(), prefix.end(), text.begin(), [](char a, char b) { return fold(a) == fold(b); });
}

}  // namespace

std::size_t edit_distance(std::string_view a, std::string_view b) {
  // Three rolling rows of the optimal-string-alignment table.
  std::vector<std::size_t> before(b.size() + 1), previous(b.size() + 1), current(b.size() + 1);
  std::iota(previous.begin(), previous.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    current[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = fold(a[i - 1]) == fold(b[j - 1]) ? 0 : 1;
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, previous[j - 1] + cost});
      if (i > 1 && j > 1 && fold(a[i - 1]) == fold(b[j - 2]) && fold(a[i - 2]) == fold(b[j - 1])) {
        current[j] = std::min(current[j], before[j - 2] + 1);
      }
    }
    std::swap(before, previous);
    std::swap(previous, current);
  }
  return previous[b.size()];
}

NameSuggester::NameSuggester(std::string_view typed) : typed_(typed) {}

void NameSuggester::consider(std::string_view candidate) {
  std::size_t distance = edit_distance(typed_, candidate);
  if (typed_.size() >= 3 && starts_with_folded(candidate, typed_)) distance = std::min<std::size_t>(distance, 1);
  const std::size_t allowed = std::max<std::size_t>(2, std::max(typed_.size(), candidate.size()) / 3);
  if (distance > allowed) return;
  scored_.push_back({distance, scored_.size(), std::string(candidate)});
}

std::vector<std::string> NameSuggester::best(std::size_t count) const {
  std::vector<Scored> sorted = scored_;
  std::stable_sort(sorted.begin(), sorted.end(), [](const Scored& a, const Scored& b) {
    return a.distance != b.distance ? a.distance < b.distance : a.order < b.order;
  });
  std::vector<std::string> names;
  for (const Scored& entry : sorted) {
    if (names.size() == count) break;
    if (std::find(names.begin(), names.end(), entry.name) == names.end()) names.push_back(entry.name);
  }
  return names;
}

std::vector<std::string> closest_names(std::string_view typed, const std::vector<std::string>& candidates,
                                       std::size_t count) {
  NameSuggester suggester(typed);
  for (const std::string& candidate : candidates) suggester.consider(candidate);
  return suggester.best(count);
}

}  // namespace hilemu::common
