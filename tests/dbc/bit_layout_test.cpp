#include <gtest/gtest.h>

#include "dbc/bit_layout.hpp"

namespace hilemu::dbc {
namespace {

TEST(BitLayout, IntelByteAlignedSixteenBitsReadLowByteFirst) {
  std::uint8_t data[64] = {0x34, 0x12};
  const BitLayout layout = BitLayout::make(0, 16, ByteOrder::little_endian);
  EXPECT_EQ(layout.extract(data), 0x1234U);
}

}  // namespace
}  // namespace hilemu::dbc
