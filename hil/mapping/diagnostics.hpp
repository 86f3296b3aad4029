#pragma once
// The problems found in a mapping file, each at its place ("file:line:column: error: context:
// text"). They are collected rather than thrown so that a user sees every mistake at once, errors
// in file order whatever part of the resolver found them.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

namespace hilemu::hil::mapping {

inline constexpr std::size_t max_listed_diagnostics = 100;

class Diagnostics {
 public:
  explicit Diagnostics(std::string source) : source_(std::move(source)) {}

  const std::string& source() const noexcept { return source_; }
  // "file:line:column", or "file" for a place TOML does not know.
  std::string location(const toml::source_region& where) const;

  void error(const toml::source_region& where, std::string_view context, std::string_view text);
  void warning(const toml::source_region& where, std::string_view context, std::string_view text);
  bool has_errors() const noexcept { return !errors_.empty(); }

  std::vector<std::string> take_errors();  // sorted by line, then column; the first max_listed_diagnostics
  std::uint64_t errors_not_listed() const noexcept { return errors_not_listed_; }
  std::vector<std::string> take_warnings();

 private:
  struct Located {
    std::uint32_t line;
    std::uint32_t column;
    std::string text;
  };
  void keep_first_errors();

  std::string source_;
  // The first max_listed_diagnostics errors by position (and as many warnings): a file of five million
  // bad tables wrote 667 MB of errors. The others are counted, and said in one last line.
  std::vector<Located> errors_;
  std::uint64_t errors_not_listed_ = 0;
  std::vector<std::string> warnings_;
  std::uint64_t warnings_not_listed_ = 0;
};

// "'a', 'b'"
std::string quoted_list(const std::vector<std::string>& names);
// " (did you mean 'a', 'b'?)" for the candidates close to `wanted`, or "".
std::string did_you_mean(std::string_view wanted, const std::vector<std::string>& candidates);
// The same for names already chosen.
std::string suggested(const std::vector<std::string>& best);

}  // namespace hilemu::hil::mapping
