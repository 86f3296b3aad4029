#include "can/text_line_reader.hpp"

#include <limits>

namespace hilemu::can {

TextLineReader::TextLineReader(std::istream& input, std::size_t max_length)
    : input_(input), max_length_(max_length), buffer_(max_length + 2) {}

bool TextLineReader::next(Line& line) {
  if (!input_.good()) return false;
  input_.getline(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  const auto extracted = static_cast<std::uint64_t>(input_.gcount());
  if (extracted == 0 && input_.eof()) return false;
  line.number = ++line_number_;
  line.byte_offset = byte_offset_;
  byte_offset_ += extracted;
  line.too_long = false;
  if (input_.fail() && !input_.eof()) {
    // The buffer filled before a line end: pass over the rest of the line without keeping it.
    input_.clear();
    input_.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
    byte_offset_ += static_cast<std::uint64_t>(input_.gcount());
    line.too_long = true;
    line.terminated = !input_.eof();
    line.text = {};
    line.start = std::string_view(buffer_.data(), max_length_);
    return true;
  }
  line.terminated = !input_.eof();
  std::size_t length = line.terminated ? extracted - 1 : extracted;
  if (length > 0 && buffer_[length - 1] == '\r') --length;
  if (length > max_length_) {
    line.too_long = true;
    line.text = {};
    line.start = std::string_view(buffer_.data(), max_length_);
    return true;
  }
  line.text = std::string_view(buffer_.data(), length);
  line.start = {};
  return true;
}

}  // namespace hilemu::can
