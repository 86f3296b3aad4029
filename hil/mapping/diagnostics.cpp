#include "hil/mapping/diagnostics.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "common/name_suggestion.hpp"

namespace hilemu::hil::mapping {

std::string Diagnostics::location(const toml::source_region& where) const {
  if (where.begin.line == 0) return source_;
  return fmt::format("{}:{}:{}", source_, where.begin.line, where.begin.column);
}

void Diagnostics::error(const toml::source_region& where, std::string_view context, std::string_view text) {
  errors_.push_back(
      {where.begin.line, where.begin.column, fmt::format("{}: error: {}: {}", location(where), context, text)});
  if (errors_.size() >= 2 * max_listed_diagnostics) keep_first_errors();
}

void Diagnostics::warning(const toml::source_region& where, std::string_view context, std::string_view text) {
  if (warnings_.size() == max_listed_diagnostics) {
    ++warnings_not_listed_;
    return;
  }
  warnings_.push_back(fmt::format("{}: warning: {}: {}", location(where), context, text));
}

// Sorted by position, the first max_listed_diagnostics kept (errors come in the order the mapping is
// resolved, not the file's).
void Diagnostics::keep_first_errors() {
  std::stable_sort(errors_.begin(), errors_.end(), [](const Located& a, const Located& b) {
    return a.line != b.line ? a.line < b.line : a.column < b.column;
  });
  if (errors_.size() > max_listed_diagnostics) {
    errors_not_listed_ += errors_.size() - max_listed_diagnostics;
    errors_.resize(max_listed_diagnostics);
  }
}

std::vector<std::string> Diagnostics::take_errors() {
  keep_first_errors();
  std::vector<std::string> texts;
  for (Located& located : errors_) texts.push_back(std::move(located.text));
  errors_.clear();
  return texts;
}

std::vector<std::string> Diagnostics::take_warnings() {
  if (warnings_not_listed_ > 0) {
    warnings_.push_back(
        fmt::format("{}: warning: {} more warnings after these (not listed)", source_, warnings_not_listed_));
    warnings_not_listed_ = 0;
  }
  return std::move(warnings_);
}

std::string quoted_list(const std::vector<std::string>& names) {
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i) text += fmt::format("{}'{}'", i ? ", " : "", names[i]);
  return text;
}

std::string did_you_mean(std::string_view wanted, const std::vector<std::string>& candidates) {
  return suggested(common::closest_names(wanted, candidates));
}

std::string suggested(const std::vector<std::string>& best) {
  if (best.empty()) return {};
  return " (did you mean " + quoted_list(best) + "?)";
}

}  // namespace hilemu::hil::mapping
