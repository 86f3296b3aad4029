#include "hil/name_suggestions.hpp"

#include <algorithm>

#include "dbc/name_suggestion.hpp"

namespace hilemu::hil {

std::vector<std::string> closest_names(std::string_view typed, const std::vector<std::string>& candidates) {
  const std::size_t limit = std::max<std::size_t>(2, typed.size() / 3);
  std::vector<std::pair<std::size_t, std::string>> scored;
  for (const std::string& candidate : candidates) {
    std::size_t distance = dbc::edit_distance(typed, candidate);
    const bool prefix = typed.size() >= 3 && candidate.rfind(typed, 0) == 0;
    if (prefix) distance = std::min<std::size_t>(distance, 1);
    if (distance <= limit) scored.emplace_back(distance, candidate);
  }
  std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> names;
  for (std::size_t i = 0; i < scored.size() && i < 3; ++i) names.push_back(scored[i].second);
  return names;
}

std::string did_you_mean(std::string_view typed, const std::vector<std::string>& candidates) {
  const std::vector<std::string> names = closest_names(typed, candidates);
  if (names.empty()) return {};
  std::string text = " (did you mean ";
  for (std::size_t i = 0; i < names.size(); ++i) text += (i ? ", " : "") + names[i];
  return text + "?)";
}

}  // namespace hilemu::hil
