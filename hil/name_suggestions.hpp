#pragma once
// "did you mean ...?" for names typed on the command line (scenarios, presets, options).

#include <string>
#include <string_view>
#include <vector>

namespace hilemu::hil {

// The candidates closest to `typed` (edit distance <= max(2, |typed|/3), or sharing its prefix), best
// first, at most three; empty when nothing is close.
std::vector<std::string> closest_names(std::string_view typed, const std::vector<std::string>& candidates);

// " (did you mean a, b?)" or "".
std::string did_you_mean(std::string_view typed, const std::vector<std::string>& candidates);

}  // namespace hilemu::hil
