#pragma once
// Which frames a bus receives, filtered in the kernel (CAN_RAW_FILTER) so that unwanted traffic on a
// busy bus never wakes the I/O thread. A frame passes when any filter matches.

#include <cstdint>
#include <span>
#include <vector>

#include <linux/can.h>

namespace hilemu::can_io {

struct IdFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0x7FF;  // identifier bits that must equal `id`'s
  bool extended = false;       // matches 29-bit identifiers only (else 11-bit only)
  bool invert = false;         // matches every frame of that format the filter would not match

  // Exactly one identifier.
  static IdFilter exact(std::uint32_t id, bool extended = false);
};

// The kernel's form: the identifier format is part of the match (CAN_EFF_FLAG in the mask), remote
// and data frames both pass.
std::vector<can_filter> to_kernel_filters(std::span<const IdFilter> filters);

}  // namespace hilemu::can_io
