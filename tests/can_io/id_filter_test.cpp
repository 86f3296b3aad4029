// The kernel's CAN_RAW_FILTER rule, as documented for SocketCAN, is
//   match = (received_can_id & can_mask) == (filter.can_id & can_mask), inverted by CAN_INV_FILTER.
// These tests apply that rule to the filters we hand the kernel, so they show which frames a bus
// would receive; the vcan tests check the same against the real kernel.

#include "can_io/id_filter.hpp"

#include <gtest/gtest.h>

namespace hilemu::can_io {
namespace {

bool kernel_passes(const can_filter& filter, std::uint32_t received_can_id) {
  const bool match = (received_can_id & filter.can_mask) == (filter.can_id & filter.can_mask & ~CAN_INV_FILTER);
  return (filter.can_id & CAN_INV_FILTER) != 0 ? !match : match;
}

bool passes(const IdFilter& filter, std::uint32_t id, bool extended, bool remote = false) {
  const IdFilter filters[] = {filter};
  const can_filter kernel = to_kernel_filters(filters).at(0);
  return kernel_passes(kernel, id | (extended ? CAN_EFF_FLAG : 0U) | (remote ? CAN_RTR_FLAG : 0U));
}

TEST(IdFilter, ExactStandardIdentifierDoesNotMatchTheSameNumberAsExtended) {
  const IdFilter filter = IdFilter::exact(0x123);
  EXPECT_TRUE(passes(filter, 0x123, false));
  EXPECT_FALSE(passes(filter, 0x124, false));
  EXPECT_FALSE(passes(filter, 0x123, true));  // 29-bit 0x00000123 is another message
}

TEST(IdFilter, RemoteFramesOfAMatchingIdentifierPass) {
  EXPECT_TRUE(passes(IdFilter::exact(0x123), 0x123, false, true));
}

TEST(IdFilter, ExtendedMaskSelectsAJ1939ParameterGroupFromAnySource) {
  // PGN 0xFEF1 at priority 6: identifier 0x18FEF1xx, xx = source address.
  const IdFilter filter{0x18FEF100, 0x1FFFFF00, true, false};
  EXPECT_TRUE(passes(filter, 0x18FEF100, true));
  EXPECT_TRUE(passes(filter, 0x18FEF1FE, true));
  EXPECT_FALSE(passes(filter, 0x18FEF200, true));
  EXPECT_FALSE(passes(filter, 0x100, false));
}

TEST(IdFilter, InvertedFilterPassesEveryOtherIdentifierOfItsFormat) {
  IdFilter filter = IdFilter::exact(0x7DF);
  filter.invert = true;
  EXPECT_FALSE(passes(filter, 0x7DF, false));
  EXPECT_TRUE(passes(filter, 0x7E0, false));
}

TEST(IdFilter, IdentifierBitsBeyondTheFormatAreIgnored) {
  // A stray bit above 11 bits in a standard filter must not make it unmatchable.
  const IdFilter filter{0x900 | 0x123, 0x7FF, false, false};
  EXPECT_TRUE(passes(filter, 0x123, false));
}

}  // namespace
}  // namespace hilemu::can_io
