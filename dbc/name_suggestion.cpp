#include "dbc/name_suggestion.hpp"

#include <algorithm>
#include <numeric>

#include "dbc/database.hpp"

namespace hilemu::dbc {

namespace {

char fold(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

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

NameSuggester::NameSuggester(std::string_view wanted) : wanted_(wanted) {}

void NameSuggester::consider(std::string_view candidate) {
  const std::size_t distance = edit_distance(wanted_, candidate);
  // Plausible typos only: up to a third of the longer name, at least 2 edits.
  const std::size_t allowed = std::max<std::size_t>(2, std::max(wanted_.size(), candidate.size()) / 3);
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

std::vector<std::string> suggest_message_names(const Database& database, std::string_view wanted, std::size_t count) {
  NameSuggester suggester(wanted);
  for (const Message& message : database.messages()) suggester.consider(message.name());
  return suggester.best(count);
}

std::vector<std::string> suggest_signal_names(const Message& message, std::string_view wanted, std::size_t count) {
  NameSuggester suggester(wanted);
  for (const Signal& signal : message.signals()) suggester.consider(signal.name());
  return suggester.best(count);
}

}  // namespace hilemu::dbc
