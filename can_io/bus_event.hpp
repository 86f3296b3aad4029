#pragma once
// Something the application should know about that is not a data frame: error frames from the
// controller, the interface going away and coming back, and frames lost anywhere on the way. Every
// loss is also counted in BusStatistics, so a full event queue loses detail, never the count.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "can_io/error_frame.hpp"

namespace hilemu::can_io {

enum class BusEventKind : std::uint8_t {
  error_frame,              // the controller reported an error (`error`)
  link_down,                // the interface went down (ip link set down, or carrier lost: bus-off)
  link_up,                  // the interface is up and running again; frames flow
  link_removed,             // the interface disappeared (ip link del, adapter unplugged)
  link_attached,            // an interface of that name (re)appeared and the bus bound to it
  kernel_receive_drops,     // `count` frames lost in the kernel: the socket receive buffer was full
  receive_queue_overflow,   // `count` received frames dropped: the receive queue was full
  send_queue_overflow,      // `count` frames to send dropped: the retry queue was full
  send_dropped_link_down,   // `count` frames to send dropped because the link was not up
  send_rejected,            // `count` frames the kernel refused (`error_number`, last `frame_id`)
  invalid_frames,           // `count` frames to send that were not valid CAN (id, length, flags)
  fd_frame_on_classic_bus,  // `count` FD frames refused: the bus or its interface is classic CAN
};

// How many kinds there are, for arrays indexed by kind; it follows the last enumerator (a new kind
// goes before this line and moves it; bus_event.cpp checks every kind below it has a name).
inline constexpr std::size_t bus_event_kind_count = static_cast<std::size_t>(BusEventKind::fd_frame_on_classic_bus) + 1;

const char* to_string(BusEventKind kind);

struct BusEvent {
  BusEventKind kind = BusEventKind::error_frame;
  std::chrono::nanoseconds monotonic_time{};  // when the I/O thread noticed (or the kernel received)
  std::uint64_t count = 0;
  int error_number = 0;
  std::uint32_t frame_id = 0;
  int interface_index = 0;  // link_attached: the index the bus bound to
  ErrorFrame error;
};

// One log line: "vcan0: link removed", "vcan0: error frame: bus-off", ...
std::string describe(const BusEvent& event, std::string_view interface_name);

}  // namespace hilemu::can_io
