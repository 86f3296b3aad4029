#pragma once
// Conversion between hilemu::Frame and the kernel's SocketCAN frame layout (struct can_frame /
// struct canfd_frame). Kept apart from the socket code so that the rules (which ids, lengths and flag
// combinations are valid CAN) are testable without a kernel.

#include <cstddef>
#include <cstdint>

#include <linux/can.h>

#include "can/frame.hpp"

namespace hilemu::can_io {

enum class EncodeStatus : std::uint8_t {
  ok,
  identifier_out_of_range,  // above 0x7FF (standard) or 0x1FFFFFFF (extended)
  invalid_length,           // above 8 (classic) or not an FD length (FD)
  remote_fd_frame,          // CAN FD has no remote frames
  bitrate_switch_without_fd,
};

// Static text for an EncodeStatus ("identifier out of range", ...), for messages.
const char* to_string(EncodeStatus status);

// Fills `kernel` and `size` (CAN_MTU or CANFD_MTU: what write() must be given). Allocation-free.
// `error_frame`: an error frame (CAN_ERR_FLAG, frame.id = the error class bits, classic only), as
// a fault injection sends it (docs/faults.md); vcan delivers it to the sockets with an error filter.
EncodeStatus encode_kernel_frame(const Frame& frame, canfd_frame& kernel, std::size_t& size, bool error_frame = false);

// What a read() of `size` bytes delivered: a classic frame (CAN_MTU), an FD frame (CANFD_MTU), or
// neither (any other size, e.g. a CAN XL frame), in which case `valid` is false.
struct DecodedKernelFrame {
  Frame frame;
  bool valid = false;
  bool error_frame = false;            // CAN_ERR_FLAG: a controller error report, not bus data
  bool error_state_indicator = false;  // CAN FD ESI: the sender was error passive
};
DecodedKernelFrame decode_kernel_frame(const canfd_frame& kernel, std::size_t size);

}  // namespace hilemu::can_io
