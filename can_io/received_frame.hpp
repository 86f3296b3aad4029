#pragma once
// A frame as the bus received it: the frame, when the kernel received it, and where it came from.

#include <chrono>
#include <cstdint>

#include "can/frame.hpp"

namespace hilemu::can_io {

enum class TimestampSource : std::uint8_t {
  kernel,      // the kernel's software receive timestamp (SO_TIMESTAMPING, CLOCK_REALTIME)
  user_space,  // the kernel gave none: the I/O thread's clock when it read the frame
};

enum class FrameOrigin : std::uint8_t {
  bus,    // another node (or, on vcan, a socket in another network namespace)
  local,  // another socket on this host sent it (MSG_DONTROUTE: the kernel's local loopback)
  own,    // this bus sent it (only with BusOptions::receive_own_messages)
};

struct ReceivedFrame {
  Frame frame;
  // Kernel receive time converted to CLOCK_MONOTONIC, the clock of the real-time loop. The
  // conversion uses the REALTIME-MONOTONIC offset when the I/O thread read the frame, so a wall-clock
  // step between reception and reading shifts it; `kernel_time` is the untouched original.
  std::chrono::nanoseconds monotonic_time{};
  std::chrono::nanoseconds kernel_time{};    // CLOCK_REALTIME, as the kernel stamped it
  std::chrono::nanoseconds hardware_time{};  // the controller's own timestamp; zero when it has none
  TimestampSource timestamp_source = TimestampSource::kernel;
  FrameOrigin origin = FrameOrigin::bus;
  bool error_state_indicator = false;  // CAN FD ESI bit
};

}  // namespace hilemu::can_io
