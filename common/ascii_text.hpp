#pragma once
// Case-insensitive comparison of ASCII words: the keywords of the file formats hilemu reads (an ASC's
// "CANFD" or "Begin TriggerBlock", a CSV's "True" or "Drive"), whatever the locale. Bytes beyond
// ASCII compare as they are.

#include <cstddef>
#include <string_view>

namespace hilemu {

inline bool equal_ignoring_case(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; };
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

inline bool starts_with_ignoring_case(std::string_view text, std::string_view prefix) noexcept {
  return text.size() >= prefix.size() && equal_ignoring_case(text.substr(0, prefix.size()), prefix);
}

}  // namespace hilemu
