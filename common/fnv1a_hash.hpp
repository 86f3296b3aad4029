#pragma once
// FNV-1a, 64 bit: a cheap fingerprint of what a first pass over a file read, for a second pass to
// notice that the file changed in between (input CSVs, replay inputs). Not a defence against a
// crafted collision: the files are the user's own, read twice because holding them is what costs.

#include <cstdint>
#include <string_view>

namespace hilemu {

class Fnv1aHash {
 public:
  void add_byte(std::uint8_t byte) noexcept { value_ = (value_ ^ byte) * 1099511628211ULL; }
  void add(std::uint64_t word) noexcept {  // little-endian, whatever the host
    for (int shift = 0; shift < 64; shift += 8) add_byte(static_cast<std::uint8_t>(word >> shift));
  }
  void add(std::string_view text) noexcept {
    for (const char c : text) add_byte(static_cast<unsigned char>(c));
  }
  std::uint64_t value() const noexcept { return value_; }

 private:
  std::uint64_t value_ = 14695981039346656037ULL;
};

}  // namespace hilemu
