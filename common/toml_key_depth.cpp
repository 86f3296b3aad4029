#include "common/toml_key_depth.hpp"

#include <algorithm>

namespace hilemu::common {
namespace {

// What a value's text leaves open at the end of its line: unclosed brackets of a multi-line array
// (whose lines are values, not keys) or a multi-line string (its delimiter).
struct OpenValue {
  std::size_t brackets = 0;
  std::string_view multiline;
};

void scan_value(std::string_view row, std::size_t at, OpenValue& open) {
  for (; at < row.size(); ++at) {
    if (!open.multiline.empty()) {
      const std::size_t closed = row.find(open.multiline, at);
      if (closed == std::string_view::npos) return;
      at = closed + open.multiline.size() - 1;
      open.multiline = {};
      continue;
    }
    const char c = row[at];
    if (c == '#') return;
    if (c == '[') ++open.brackets;
    if (c == ']' && open.brackets > 0) --open.brackets;
    if (c != '"' && c != '\'') continue;
    const std::string_view triple = c == '"' ? "\"\"\"" : "'''";
    if (row.substr(at, 3) == triple) {
      open.multiline = triple;
      at += 2;
      continue;
    }
    for (++at; at < row.size() && row[at] != c; ++at) {
      if (c == '"' && row[at] == '\\') ++at;
    }
  }
}

}  // namespace

std::optional<DeepTomlKey> find_deep_toml_key(std::string_view text, std::size_t limit) {
  std::size_t line = 1, begin = 0;
  OpenValue open;
  for (;;) {
    const std::size_t end = std::min(text.find('\n', begin), text.size());
    const std::string_view row = text.substr(begin, end - begin);
    if (!open.multiline.empty() || open.brackets > 0) {
      scan_value(row, 0, open);  // a line of a multi-line value
    } else if (std::size_t at = row.find_first_not_of(" \t"); at != std::string_view::npos && row[at] != '#') {
      const std::size_t start = at;
      const bool header = row[at] == '[';
      std::size_t depth = 1;
      char quote = 0;
      for (; at < row.size(); ++at) {
        const char c = row[at];
        if (quote != 0) {
          if (c == '\\' && quote == '"') {
            ++at;
          } else if (c == quote) {
            quote = 0;
          }
          continue;
        }
        if (c == '"' || c == '\'') quote = c;
        if ((header && c == ']') || (!header && c == '=')) break;
        if (c == '.' && ++depth > limit) return DeepTomlKey{line, start + 1, depth};
      }
      if (!header && at < row.size()) scan_value(row, at + 1, open);
    }
    if (end == text.size()) return std::nullopt;
    begin = end + 1;
    ++line;
  }
}

}  // namespace hilemu::common
