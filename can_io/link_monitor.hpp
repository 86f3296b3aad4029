#pragma once
// Watching network interfaces appear, disappear and change state, so that the bus notices `ip link
// set can0 down` or an unplugged adapter within the same millisecond and rebinds when it returns.
// The kernel announces every change on a NETLINK_ROUTE socket (group RTMGRP_LINK); the bus waits on
// it with Boost.Asio. query_link() is the slower, direct check (ioctl) used at start, after a netlink
// overrun, and as a periodic safety net. The parser is a pure function so it is tested without a
// kernel.

#include <cstdint>
#include <functional>
#include <span>
#include <string_view>

namespace hilemu::can_io {

// One RTM_NEWLINK or RTM_DELLINK announcement.
struct LinkMessage {
  bool removed = false;     // RTM_DELLINK
  int index = 0;            // interface index
  std::string_view name;    // IFLA_IFNAME (points into the parsed buffer; empty when absent)
  std::uint32_t flags = 0;  // IFF_* (IFF_UP, IFF_RUNNING, ...)
  std::uint32_t mtu = 0;    // IFLA_MTU; 0 when absent
  std::uint16_t type = 0;   // ARPHRD_* (ARPHRD_CAN = 280)
};

// Calls `handler` for each link message in `buffer` (what one recv() on the netlink socket
// returned). Returns false when the buffer is malformed; the messages before the fault are
// delivered.
bool parse_link_messages(std::span<const std::uint8_t> buffer, const std::function<void(const LinkMessage&)>& handler);

// A NETLINK_ROUTE socket subscribed to link changes (non-blocking, close-on-exec), or -1 with errno
// set when the kernel or sandbox refuses one.
int open_link_notification_socket();

// The present state of interface `name`, asked of the kernel directly. `socket_fd` is any socket
// (the ioctls work on every family).
struct LinkSnapshot {
  bool exists = false;
  int index = 0;
  std::uint32_t flags = 0;
  std::uint32_t mtu = 0;
  std::uint16_t type = 0;
};
LinkSnapshot query_link(int socket_fd, std::string_view name);

// Up and running (IFF_UP and IFF_RUNNING): a CAN driver clears IFF_RUNNING on bus-off.
constexpr bool link_is_running(std::uint32_t flags) { return (flags & 0x1U) != 0 && (flags & 0x40U) != 0; }

}  // namespace hilemu::can_io
