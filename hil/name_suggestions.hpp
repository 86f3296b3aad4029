#pragma once
// "did you mean ...?" for names typed on the command line (scenarios, presets, options), in the
// command line's wording; the names come from common/name_suggestion.hpp.

#include <string>
#include <string_view>
#include <vector>

namespace hilemu::hil {

// " (did you mean a, b?)" or "".
std::string did_you_mean(std::string_view typed, const std::vector<std::string>& candidates);

}  // namespace hilemu::hil
