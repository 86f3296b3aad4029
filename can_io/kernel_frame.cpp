#include "can_io/kernel_frame.hpp"

#include <algorithm>
#include <cstring>

namespace hilemu::can_io {

const char* to_string(EncodeStatus status) {
  switch (status) {
    case EncodeStatus::ok:
      return "ok";
    case EncodeStatus::identifier_out_of_range:
      return "identifier out of range";
    case EncodeStatus::invalid_length:
      return "invalid payload length";
    case EncodeStatus::remote_fd_frame:
      return "CAN FD frames cannot be remote frames";
    case EncodeStatus::bitrate_switch_without_fd:
      return "bit rate switch set on a classic frame";
  }
  return "unknown";
}

EncodeStatus encode_kernel_frame(const Frame& frame, canfd_frame& kernel, std::size_t& size, bool error_frame) {
  if (error_frame) {
    if (frame.id > CAN_ERR_MASK) return EncodeStatus::identifier_out_of_range;
    if (frame.fd || frame.remote || frame.length > Frame::max_classic_length) return EncodeStatus::invalid_length;
    std::memset(&kernel, 0, sizeof(can_frame));
    kernel.can_id = frame.id | CAN_ERR_FLAG;
    kernel.len = frame.length;
    std::memcpy(kernel.data, frame.data.data(), frame.length);
    size = CAN_MTU;
    return EncodeStatus::ok;
  }
  const std::uint32_t identifier_limit = frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK;
  if (frame.id > identifier_limit) return EncodeStatus::identifier_out_of_range;
  if (frame.fd) {
    if (frame.remote) return EncodeStatus::remote_fd_frame;
    if (!is_valid_fd_length(frame.length) || frame.length > Frame::max_fd_length) {
      return EncodeStatus::invalid_length;
    }
  } else {
    if (frame.bitrate_switch) return EncodeStatus::bitrate_switch_without_fd;
    if (frame.length > Frame::max_classic_length) return EncodeStatus::invalid_length;
  }

  std::memset(&kernel, 0, frame.fd ? sizeof(canfd_frame) : sizeof(can_frame));
  kernel.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0U) | (frame.remote ? CAN_RTR_FLAG : 0U);
  kernel.len = frame.length;  // for a remote frame: the requested length (DLC)
  if (frame.fd) {
    kernel.flags = frame.bitrate_switch ? CANFD_BRS : 0;
    size = CANFD_MTU;
  } else {
    size = CAN_MTU;
  }
  if (!frame.remote) std::memcpy(kernel.data, frame.data.data(), frame.length);
  return EncodeStatus::ok;
}

DecodedKernelFrame decode_kernel_frame(const canfd_frame& kernel, std::size_t size) {
  DecodedKernelFrame decoded;
  const bool fd = size == CANFD_MTU;
  if (!fd && size != CAN_MTU) return decoded;
  decoded.valid = true;
  decoded.error_frame = (kernel.can_id & CAN_ERR_FLAG) != 0;
  Frame& frame = decoded.frame;
  frame.extended = (kernel.can_id & CAN_EFF_FLAG) != 0;
  frame.id = kernel.can_id & (frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  if (decoded.error_frame) frame.id = kernel.can_id & CAN_ERR_MASK;
  frame.fd = fd;
  frame.remote = !fd && (kernel.can_id & CAN_RTR_FLAG) != 0;
  frame.bitrate_switch = fd && (kernel.flags & CANFD_BRS) != 0;
  decoded.error_state_indicator = fd && (kernel.flags & CANFD_ESI) != 0;
  const std::size_t limit = fd ? Frame::max_fd_length : Frame::max_classic_length;
  frame.length = static_cast<std::uint8_t>(std::min<std::size_t>(kernel.len, limit));
  if (!frame.remote) std::memcpy(frame.data.data(), kernel.data, frame.length);
  return decoded;
}

}  // namespace hilemu::can_io
