#pragma once
// A frame on a bus: the frame, which bus (channel) it is on, and when it was seen. The one type for a
// frame received from SocketCAN, a frame the session sends, and an entry of a frame log (candump,
// ...), so that live runs, recordings and replays hand the same value around.
//
// The channel is an index into the run's list of buses (the mapping's [buses], in order; 0 when there
// is one). Names of channels (vcan0, can1, a log's "1") belong to whoever binds buses to interfaces or
// files: a frame carries only the index, so that the deterministic core never handles strings.
// The times are metadata: no decision of the session depends on them.

#include <chrono>
#include <cstdint>

#include "can/frame.hpp"

namespace hilemu::can {

using Channel = std::uint16_t;

enum class TimestampSource : std::uint8_t {
  kernel,      // the kernel's software receive timestamp (SO_TIMESTAMPING, CLOCK_REALTIME)
  user_space,  // the kernel gave none: the I/O thread's clock when it read the frame
  log,         // read from a log file
  simulated,   // sent by the session: the simulated time of its tick
};

enum class FrameOrigin : std::uint8_t {
  bus,    // another node (or, on vcan, a socket in another network namespace)
  local,  // another socket on this host sent it (MSG_DONTROUTE: the kernel's local loopback)
  own,    // this bus sent it (only with BusOptions::receive_own_messages)
};

enum class Direction : std::uint8_t { unknown, receive, transmit };

struct TimedFrame {
  Frame frame;
  Channel channel = 0;
  // Wall-clock time (CLOCK_REALTIME as the kernel stamped it, or a log's time stamp); 0: unknown.
  std::chrono::nanoseconds time{};
  // Live reception only: `time` converted to CLOCK_MONOTONIC, the clock of the real-time loop, with
  // the REALTIME-MONOTONIC offset at reading time (a wall-clock step in between shifts it); 0: unknown.
  std::chrono::nanoseconds monotonic_time{};
  std::chrono::nanoseconds hardware_time{};  // the controller's own timestamp; zero when it has none
  TimestampSource timestamp_source = TimestampSource::kernel;
  FrameOrigin origin = FrameOrigin::bus;
  Direction direction = Direction::unknown;
  bool error_state_indicator = false;  // CAN FD ESI bit
  bool error_frame = false;            // a CAN error frame (CAN_ERR_FLAG): frame.id holds the error classes
};

}  // namespace hilemu::can
