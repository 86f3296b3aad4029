#pragma once
// Where a signal's raw bits sit in a payload, worked out once when the database is loaded so that the
// per-frame work is one unaligned 64-bit load, an optional byte swap and two shifts.
//
// DBC bit numbering: bit `b` is bit `b % 8` (0 = least significant) of payload byte `b / 8`.
// - Intel (`@1`, little endian): the start bit is the least significant bit of the signal; the signal
//   continues towards higher bit numbers.
// - Motorola (`@0`, big endian): the start bit is the most significant bit of the signal; the signal
//   continues towards the least significant bit of that byte and then into the next byte's bit 7
//   (the "sawtooth"). docs/dbc.md has a worked example.
//
// All accessors read or write inside a 64-byte buffer (hilemu::Frame::data), never beyond.

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>

namespace hilemu::dbc {

enum class ByteOrder : std::uint8_t {
  little_endian,  // @1, "Intel"
  big_endian,     // @0, "Motorola"
};

class BitLayout {
 public:
  static constexpr std::uint32_t buffer_size = 64;   // bytes every accessor may touch
  static constexpr std::uint32_t unusable = 0xFFFF;  // required_length() of a layout that cannot be used

  BitLayout() = default;

  // `start_bit` and `length` exactly as written in `SG_ ... : start|length@order`.
  static BitLayout make(std::uint32_t start_bit, std::uint32_t length, ByteOrder order) noexcept;

  // Bytes a payload must have to contain every bit of the signal; `unusable` when the signal has
  // no bits, more than 64 bits, or bits beyond a 64-byte payload.
  std::uint32_t required_length() const noexcept { return required_length_; }
  bool usable() const noexcept { return required_length_ != unusable; }
  std::uint32_t length() const noexcept { return length_; }

  // Raw field value, zero-extended. `data` must be a 64-byte buffer; the layout must be usable.
  std::uint64_t extract(const std::uint8_t* data) const noexcept {
    if (flags_ & wide_flag) [[unlikely]]
      return extract_wide(data);
    return (load(data) << left_) >> right_;
  }
  // Raw field value sign-extended from its top bit (two's complement).
  std::int64_t extract_signed(const std::uint8_t* data) const noexcept {
    if (flags_ & wide_flag) [[unlikely]]
      return sign_extend(extract_wide(data));
    return static_cast<std::int64_t>(load(data) << left_) >> right_;
  }
  // Writes the low `length()` bits of `raw`, leaving every other bit of the buffer unchanged.
  void insert(std::uint8_t* data, std::uint64_t raw) const noexcept;

  // Sets the bits the signal occupies in `occupancy` (payload bit numbers byte * 8 + bit).
  void mark(std::array<std::uint64_t, 8>& occupancy) const noexcept;

  std::int64_t sign_extend(std::uint64_t raw) const noexcept {
    const unsigned unused = 64U - length_;
    return static_cast<std::int64_t>(raw << unused) >> unused;
  }

 private:
  static constexpr std::uint8_t big_endian_flag = 1;
  static constexpr std::uint8_t wide_flag = 2;  // spans nine bytes (only possible for long signals)

  std::uint64_t load(const std::uint8_t* data) const noexcept {
    std::uint64_t word;
    std::memcpy(&word, data + window_, sizeof word);
    const bool swap = (flags_ & big_endian_flag) ? std::endian::native == std::endian::little
                                                 : std::endian::native == std::endian::big;
    return swap ? __builtin_bswap64(word) : word;
  }
  void store(std::uint8_t* data, std::uint64_t word) const noexcept;
  std::uint64_t extract_wide(const std::uint8_t* data) const noexcept;
  void insert_wide(std::uint8_t* data, std::uint64_t raw) const noexcept;

  std::uint16_t required_length_ = unusable;
  std::uint8_t window_ = 0;  // first byte of the 8-byte window that holds the signal
  std::uint8_t left_ = 0;    // extract = (window << left_) >> right_; wide layouts: bit offset
  std::uint8_t right_ = 0;
  std::uint8_t flags_ = 0;
  std::uint8_t length_ = 0;
  std::uint16_t first_position_ = 0;  // Intel: start bit; Motorola: big-endian position of the MSB
};

}  // namespace hilemu::dbc
