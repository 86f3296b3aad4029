#pragma once
// Small helpers for the DBC tests: load text, find diagnostics by code and position.

#include <gtest/gtest.h>

#include <string>
#include <string_view>

#include "dbc/parser.hpp"

namespace hilemu::dbc::test {

inline LoadResult load_text(std::string_view text, LoadOptions options = {}) {
  return parse(text, "test.dbc", options);
}

inline std::string describe(const LoadResult& result) {
  std::string text;
  for (const Diagnostic& diagnostic : result.diagnostics) text += "  " + to_string(diagnostic) + "\n";
  return text.empty() ? "  (no diagnostics)\n" : text;
}

// A diagnostic with this severity and code at this line (and column, unless 0).
inline ::testing::AssertionResult has_diagnostic(const LoadResult& result, Severity severity, DiagnosticCode code,
                                                 std::uint32_t line, std::uint32_t column = 0) {
  for (const Diagnostic& diagnostic : result.diagnostics) {
    if (diagnostic.severity == severity && diagnostic.code == code && diagnostic.location.line == line &&
        (column == 0 || diagnostic.location.column == column)) {
      return ::testing::AssertionSuccess();
    }
  }
  return ::testing::AssertionFailure() << "no " << to_string(severity) << " with code " << static_cast<int>(code)
                                       << " at " << line << ":" << column << "; got\n"
                                       << describe(result);
}

inline std::size_t count(const LoadResult& result, DiagnosticCode code) {
  std::size_t n = 0;
  for (const Diagnostic& diagnostic : result.diagnostics) n += diagnostic.code == code;
  return n;
}

}  // namespace hilemu::dbc::test
