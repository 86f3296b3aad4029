// BitLayout against the DBC definition itself, walked one bit at a time: Intel signals count up
// from the start bit; Motorola signals start at their MSB and walk down each byte, then continue at
// bit 7 of the next byte (the "sawtooth").

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "dbc/bit_layout.hpp"

namespace hilemu::dbc {
namespace {

// Payload bit numbers (byte * 8 + bit) of a signal, from its LSB to its MSB.
std::vector<std::uint32_t> bits_lsb_first(std::uint32_t start, std::uint32_t length, ByteOrder order) {
  std::vector<std::uint32_t> bits;
  if (order == ByteOrder::little_endian) {
    for (std::uint32_t i = 0; i < length; ++i) bits.push_back(start + i);
    return bits;
  }
  std::uint32_t bit = start;  // MSB
  for (std::uint32_t i = 0; i < length; ++i) {
    bits.push_back(bit);
    bit = bit % 8 == 0 ? bit + 15 : bit - 1;
  }
  return {bits.rbegin(), bits.rend()};
}

std::uint64_t reference_extract(const std::uint8_t* data, std::uint32_t start, std::uint32_t length, ByteOrder order) {
  std::uint64_t value = 0;
  const auto bits = bits_lsb_first(start, length, order);
  for (std::size_t i = 0; i < bits.size(); ++i) {
    value |= static_cast<std::uint64_t>((data[bits[i] / 8] >> (bits[i] % 8)) & 1U) << i;
  }
  return value;
}

bool reference_fits(std::uint32_t start, std::uint32_t length, ByteOrder order, std::uint32_t bytes) {
  for (const std::uint32_t bit : bits_lsb_first(start, length, order)) {
    if (bit >= bytes * 8) return false;
  }
  return true;
}

TEST(BitLayout, IntelSixteenBitsAtBitZeroReadTheLowByteFirst) {
  std::uint8_t data[64] = {0x34, 0x12};
  EXPECT_EQ(BitLayout::make(0, 16, ByteOrder::little_endian).extract(data), 0x1234U);
}

TEST(BitLayout, MotorolaSixteenBitsAtBitSevenReadTheHighByteFirst) {
  std::uint8_t data[64] = {0x12, 0x34};
  EXPECT_EQ(BitLayout::make(7, 16, ByteOrder::big_endian).extract(data), 0x1234U);
}

TEST(BitLayout, MotorolaTwelveBitsStartingMidByteTakeTheNextByteFromItsTop) {
  // Start bit 3: bits 3..0 of byte 0 are the top nibble, byte 1 the low eight bits.
  std::uint8_t data[64] = {0xA5, 0x3C};
  EXPECT_EQ(BitLayout::make(3, 12, ByteOrder::big_endian).extract(data), 0x53CU);
}

TEST(BitLayout, SignedExtractionExtendsTheTopBit) {
  std::uint8_t data[64] = {0x0F << 4};  // bits 4..7 = 1111
  const BitLayout layout = BitLayout::make(4, 4, ByteOrder::little_endian);
  EXPECT_EQ(layout.extract(data), 0xFU);
  EXPECT_EQ(layout.extract_signed(data), -1);
}

TEST(BitLayout, RequiredLengthCountsTheBytesTheSignalTouches) {
  EXPECT_EQ(BitLayout::make(0, 8, ByteOrder::little_endian).required_length(), 1U);
  EXPECT_EQ(BitLayout::make(60, 8, ByteOrder::little_endian).required_length(), 9U);
  EXPECT_EQ(BitLayout::make(7, 16, ByteOrder::big_endian).required_length(), 2U);
  EXPECT_EQ(BitLayout::make(0, 2, ByteOrder::big_endian).required_length(), 2U);  // bit 0, then bit 15
  EXPECT_FALSE(BitLayout::make(0, 0, ByteOrder::little_endian).usable());
  EXPECT_FALSE(BitLayout::make(0, 65, ByteOrder::little_endian).usable());
  EXPECT_FALSE(BitLayout::make(505, 8, ByteOrder::little_endian).usable());  // ends beyond byte 63
  EXPECT_FALSE(BitLayout::make(4000, 1, ByteOrder::little_endian).usable());
}

// Every start bit and length in a 64-byte payload, both byte orders, against the bit walk: extract
// of random payloads, insert of random values leaving every other bit alone, and the fit check.
TEST(BitLayout, MatchesTheBitByBitDefinitionEverywhereInA64BytePayload) {
  std::mt19937_64 random(7);
  std::size_t checked = 0;
  for (const ByteOrder order : {ByteOrder::little_endian, ByteOrder::big_endian}) {
    for (std::uint32_t length = 1; length <= 64; ++length) {
      for (std::uint32_t start = 0; start < 512; ++start) {
        const BitLayout layout = BitLayout::make(start, length, order);
        const bool fits = reference_fits(start, length, order, 64);
        ASSERT_EQ(layout.usable(), fits) << start << "|" << length;
        if (!fits) continue;
        for (std::uint32_t bytes = 1; bytes <= 64; bytes *= 2) {
          ASSERT_EQ(layout.required_length() <= bytes, reference_fits(start, length, order, bytes))
              << start << "|" << length;
        }
        std::uint8_t data[64];
        for (auto& byte : data) byte = static_cast<std::uint8_t>(random());
        ASSERT_EQ(layout.extract(data), reference_extract(data, start, length, order))
            << start << "|" << length << (order == ByteOrder::big_endian ? "@0" : "@1");
        std::uint8_t before[64];
        std::copy(std::begin(data), std::end(data), before);
        const std::uint64_t value = random() & (length == 64 ? ~0ULL : (1ULL << length) - 1);
        layout.insert(data, value);
        ASSERT_EQ(reference_extract(data, start, length, order), value) << start << "|" << length;
        // Bits outside the signal are unchanged.
        std::uint8_t expected[64];
        std::copy(std::begin(before), std::end(before), expected);
        for (const std::uint32_t bit : bits_lsb_first(start, length, order)) {
          expected[bit / 8] =
              static_cast<std::uint8_t>((expected[bit / 8] & ~(1U << (bit % 8))) | (data[bit / 8] & (1U << (bit % 8))));
        }
        ASSERT_TRUE(std::equal(std::begin(data), std::end(data), std::begin(expected))) << start << "|" << length;
        std::array<std::uint64_t, 8> occupancy{};
        layout.mark(occupancy);
        std::array<std::uint64_t, 8> reference{};
        for (const std::uint32_t bit : bits_lsb_first(start, length, order)) reference[bit / 64] |= 1ULL << (bit % 64);
        ASSERT_EQ(occupancy, reference) << start << "|" << length;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 20000U);
}

}  // namespace
}  // namespace hilemu::dbc
