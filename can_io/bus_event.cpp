#include "can_io/bus_event.hpp"

#include <cstring>

#include <fmt/format.h>

namespace hilemu::can_io {
namespace {

std::string frames(std::uint64_t count) { return fmt::format("{} frame{}", count, count == 1 ? "" : "s"); }

constexpr const char* name_of(BusEventKind kind) {
  switch (kind) {
    case BusEventKind::error_frame:
      return "error frame";
    case BusEventKind::link_down:
      return "link down";
    case BusEventKind::link_up:
      return "link up";
    case BusEventKind::link_removed:
      return "link removed";
    case BusEventKind::link_attached:
      return "link attached";
    case BusEventKind::kernel_receive_drops:
      return "kernel receive drops";
    case BusEventKind::receive_queue_overflow:
      return "receive queue overflow";
    case BusEventKind::send_queue_overflow:
      return "send queue overflow";
    case BusEventKind::send_dropped_link_down:
      return "send dropped, link down";
    case BusEventKind::send_rejected:
      return "send rejected";
    case BusEventKind::invalid_frames:
      return "invalid frames";
    case BusEventKind::fd_frame_on_classic_bus:
      return "FD frame on a classic bus";
  }
  return nullptr;
}

// bus_event_kind_count follows the last kind: every kind below it has a name, the value at it none.
static_assert(name_of(static_cast<BusEventKind>(bus_event_kind_count - 1)) != nullptr);
static_assert(name_of(static_cast<BusEventKind>(bus_event_kind_count)) == nullptr);

}  // namespace

const char* to_string(BusEventKind kind) {
  const char* name = name_of(kind);
  return name != nullptr ? name : "unknown event";
}

std::string describe(const BusEvent& event, std::string_view interface_name) {
  switch (event.kind) {
    case BusEventKind::error_frame:
      return fmt::format("{}: error frame: {}", interface_name, describe(event.error));
    case BusEventKind::link_down:
      return fmt::format("{}: link down; frames to send are dropped until it is up again", interface_name);
    case BusEventKind::link_up:
      return fmt::format("{}: link up", interface_name);
    case BusEventKind::link_removed:
      return fmt::format("{}: interface removed; waiting for it to return", interface_name);
    case BusEventKind::link_attached:
      return fmt::format("{}: attached to the interface (index {})", interface_name, event.interface_index);
    case BusEventKind::kernel_receive_drops:
      return fmt::format("{}: {} received, lost in the kernel (socket receive buffer full)", interface_name,
                         frames(event.count));
    case BusEventKind::receive_queue_overflow:
      return fmt::format(
          "{}: {} received, dropped (receive queue full: drain it more often or make it "
          "larger)",
          interface_name, frames(event.count));
    case BusEventKind::send_queue_overflow:
      return fmt::format("{}: {} to send, dropped (the kernel pushed back and the retry queue was full)",
                         interface_name, frames(event.count));
    case BusEventKind::send_dropped_link_down:
      return fmt::format("{}: {} to send, dropped while the link was not up", interface_name, frames(event.count));
    case BusEventKind::send_rejected:
      return fmt::format("{}: {} refused by the kernel (last: id 0x{:X}: {})", interface_name, frames(event.count),
                         event.frame_id, std::strerror(event.error_number));
    case BusEventKind::invalid_frames:
      return fmt::format("{}: {} to send not valid CAN (identifier, length or flags; last: id 0x{:X})", interface_name,
                         frames(event.count), event.frame_id);
    case BusEventKind::fd_frame_on_classic_bus:
      return fmt::format(
          "{}: {} CAN FD refused: the bus is classic CAN (BusOptions::fd off, or the "
          "interface MTU is 16; last: id 0x{:X})",
          interface_name, frames(event.count), event.frame_id);
  }
  return fmt::format("{}: unknown event", interface_name);
}

}  // namespace hilemu::can_io
