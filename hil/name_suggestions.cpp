#include "hil/name_suggestions.hpp"

#include "common/name_suggestion.hpp"

namespace hilemu::hil {

std::string did_you_mean(std::string_view typed, const std::vector<std::string>& candidates) {
  const std::vector<std::string> names = common::closest_names(typed, candidates);
  if (names.empty()) return {};
  std::string text = " (did you mean ";
  for (std::size_t i = 0; i < names.size(); ++i) text += (i ? ", " : "") + names[i];
  return text + "?)";
}

}  // namespace hilemu::hil
