#include "dbc/bit_layout.hpp"

#include <algorithm>

namespace hilemu::dbc {

namespace {

constexpr std::uint64_t low_mask(std::uint32_t bits) {
  return bits >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1U;
}

// Motorola signals are easiest to reason about in "big-endian positions": position 0 is the most
// significant bit of byte 0, position 8 the most significant bit of byte 1, and so on. A Motorola
// signal occupies consecutive positions from its MSB to its LSB.
constexpr std::uint32_t big_endian_position(std::uint32_t dbc_bit) { return (dbc_bit / 8) * 8 + 7 - dbc_bit % 8; }

}  // namespace

BitLayout BitLayout::make(std::uint32_t start_bit, std::uint32_t length, ByteOrder order) noexcept {
  BitLayout layout;
  if (length == 0 || length > 64 || start_bit >= buffer_size * 8) return layout;
  layout.length_ = static_cast<std::uint8_t>(length);
  layout.right_ = static_cast<std::uint8_t>(64 - length);

  const std::uint32_t first = order == ByteOrder::little_endian ? start_bit : big_endian_position(start_bit);
  const std::uint32_t last = first + length - 1;  // Intel: payload bit of the MSB; Motorola: position of the LSB
  if (last / 8 >= buffer_size) return layout;
  layout.required_length_ = static_cast<std::uint16_t>(last / 8 + 1);
  layout.first_position_ = static_cast<std::uint16_t>(first);
  if (order == ByteOrder::big_endian) layout.flags_ |= big_endian_flag;

  const std::uint32_t window = std::min(first / 8, buffer_size - 8);
  const std::uint32_t offset = first - window * 8;  // first bit of the signal inside the window
  if (offset + length <= 64) {
    layout.window_ = static_cast<std::uint8_t>(window);
    // Shifting left drops the bits above the signal, shifting right those below it.
    layout.left_ = static_cast<std::uint8_t>(order == ByteOrder::little_endian ? 64 - (offset + length) : offset);
  } else {
    // Nine bytes: the window starts at the signal's first byte and one more byte follows it.
    layout.flags_ |= wide_flag;
    layout.window_ = static_cast<std::uint8_t>(first / 8);
    layout.left_ = static_cast<std::uint8_t>(first % 8);
  }
  return layout;
}

void BitLayout::store(std::uint8_t* data, std::uint64_t word) const noexcept {
  const bool swap =
      (flags_ & big_endian_flag) ? std::endian::native == std::endian::little : std::endian::native == std::endian::big;
  if (swap) word = __builtin_bswap64(word);
  std::memcpy(data + window_, &word, sizeof word);
}

std::uint64_t BitLayout::extract_wide(const std::uint8_t* data) const noexcept {
  const std::uint64_t word = load(data);
  const std::uint32_t offset = left_;
  const std::uint64_t next = data[window_ + 8U];
  if (!(flags_ & big_endian_flag)) {
    // Low 64 - offset bits come from the window, the rest from the low bits of the next byte.
    return ((word >> offset) | (next << (64 - offset))) & low_mask(length_);
  }
  // High 64 - offset bits come from the window, the remaining `rest` bits from the top of the next byte.
  const std::uint32_t rest = length_ - (64 - offset);
  const std::uint64_t high = word & low_mask(64 - offset);
  return (high << rest) | (next >> (8 - rest));
}

void BitLayout::insert(std::uint8_t* data, std::uint64_t raw) const noexcept {
  if (!usable()) return;
  raw &= low_mask(length_);
  if (flags_ & wide_flag) {
    insert_wide(data, raw);
    return;
  }
  const std::uint32_t shift = right_ - left_;  // position of the signal's LSB in the window
  const std::uint64_t mask = low_mask(length_) << shift;
  const std::uint64_t word = (load(data) & ~mask) | (raw << shift);
  store(data, word);
}

void BitLayout::insert_wide(std::uint8_t* data, std::uint64_t raw) const noexcept {
  const std::uint32_t offset = left_;
  std::uint8_t& next = data[window_ + 8U];
  const std::uint32_t rest = length_ - (64 - offset);
  if (!(flags_ & big_endian_flag)) {
    const std::uint64_t word = (load(data) & low_mask(offset)) | (raw << offset);
    store(data, word);
    const auto rest_mask = static_cast<std::uint8_t>(low_mask(rest));
    next = static_cast<std::uint8_t>((next & ~rest_mask) | ((raw >> (64 - offset)) & rest_mask));
    return;
  }
  const std::uint64_t word = (load(data) & ~low_mask(64 - offset)) | (raw >> rest);
  store(data, word);
  const auto keep = static_cast<std::uint8_t>(low_mask(8 - rest));
  next = static_cast<std::uint8_t>((next & keep) | ((raw & low_mask(rest)) << (8 - rest)));
}

void BitLayout::mark(std::array<std::uint64_t, 8>& occupancy) const noexcept {
  if (!usable()) return;
  for (std::uint32_t i = 0; i < length_; ++i) {
    const std::uint32_t position = first_position_ + i;
    // Intel positions are payload bit numbers; Motorola positions count from the MSB of byte 0.
    const std::uint32_t bit = (flags_ & big_endian_flag) ? (position / 8) * 8 + 7 - position % 8 : position;
    occupancy[bit / 64] |= std::uint64_t{1} << (bit % 64);
  }
}

}  // namespace hilemu::dbc
