#include "can_io/id_filter.hpp"

namespace hilemu::can_io {

IdFilter IdFilter::exact(std::uint32_t id, bool extended) {
  return IdFilter{id, extended ? CAN_EFF_MASK : CAN_SFF_MASK, extended, false};
}

std::vector<can_filter> to_kernel_filters(std::span<const IdFilter> filters) {
  std::vector<can_filter> kernel;
  kernel.reserve(filters.size());
  for (const IdFilter& filter : filters) {
    const std::uint32_t identifier_mask = filter.extended ? CAN_EFF_MASK : CAN_SFF_MASK;
    can_filter entry{};
    entry.can_id =
        (filter.id & identifier_mask) | (filter.extended ? CAN_EFF_FLAG : 0U) | (filter.invert ? CAN_INV_FILTER : 0U);
    entry.can_mask = (filter.mask & identifier_mask) | CAN_EFF_FLAG;
    kernel.push_back(entry);
  }
  return kernel;
}

}  // namespace hilemu::can_io
