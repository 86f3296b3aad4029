#pragma once
// Lines of a text frame log (candump today, Vector ASC next), read in bounded memory: a line longer
// than the limit is reported as too long and passed over without being stored, so that a 200 MB
// line costs a fixed buffer, not 200 MB (and not the tokens of 200 MB). Counts lines and bytes for
// locations; takes "\n" and "\r\n" line ends.

#include <cstdint>
#include <istream>
#include <string_view>
#include <vector>

namespace hilemu::can {

class TextLineReader {
 public:
  struct Line {
    std::string_view text;          // without the line end; empty when too_long; valid until next()
    std::uint64_t number = 0;       // 1-based
    std::uint64_t byte_offset = 0;  // of the line's first byte in the input
    bool terminated = true;         // false for a last line without a line end
    bool too_long = false;          // longer than max_length bytes: not kept
    std::string_view start;         // too_long: its first max_length bytes (what kind of line it is)
  };

  TextLineReader(std::istream& input, std::size_t max_length);
  // False at the end of the input.
  bool next(Line& line);
  std::size_t max_length() const { return max_length_; }

 private:
  std::istream& input_;
  std::size_t max_length_;
  std::vector<char> buffer_;  // max_length + '\r' + the terminating '\0' that getline stores
  std::uint64_t line_number_ = 0;
  std::uint64_t byte_offset_ = 0;
};

}  // namespace hilemu::can
