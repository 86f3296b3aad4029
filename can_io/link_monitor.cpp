#include "can_io/link_monitor.hpp"

#include <cerrno>
#include <cstring>

#include <net/if.h>  // before the linux/ headers: glibc's and the kernel's if.h coexist only that way

#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

namespace hilemu::can_io {

static_assert(IFF_UP == 0x1 && IFF_RUNNING == 0x40, "link_is_running() hard-codes these flags");

bool parse_link_messages(std::span<const std::uint8_t> buffer, const std::function<void(const LinkMessage&)>& handler) {
  std::size_t offset = 0;
  while (offset + sizeof(nlmsghdr) <= buffer.size()) {
    nlmsghdr header;
    std::memcpy(&header, buffer.data() + offset, sizeof header);
    if (header.nlmsg_len < sizeof(nlmsghdr) || header.nlmsg_len > buffer.size() - offset) return false;
    const std::uint8_t* message = buffer.data() + offset;
    const std::size_t message_length = header.nlmsg_len;
    offset += NLMSG_ALIGN(header.nlmsg_len);

    if (header.nlmsg_type == NLMSG_DONE) break;
    if (header.nlmsg_type != RTM_NEWLINK && header.nlmsg_type != RTM_DELLINK) continue;
    if (message_length < NLMSG_LENGTH(sizeof(ifinfomsg))) return false;

    ifinfomsg info;
    std::memcpy(&info, message + NLMSG_HDRLEN, sizeof info);
    LinkMessage link;
    link.removed = header.nlmsg_type == RTM_DELLINK;
    link.index = info.ifi_index;
    link.flags = info.ifi_flags;
    link.type = info.ifi_type;

    std::size_t attribute_offset = NLMSG_LENGTH(sizeof(ifinfomsg));
    attribute_offset = NLMSG_ALIGN(attribute_offset);
    while (attribute_offset + sizeof(rtattr) <= message_length) {
      rtattr attribute;
      std::memcpy(&attribute, message + attribute_offset, sizeof attribute);
      if (attribute.rta_len < sizeof(rtattr) || attribute.rta_len > message_length - attribute_offset) {
        return false;
      }
      const std::uint8_t* payload = message + attribute_offset + RTA_LENGTH(0);
      const std::size_t payload_length = attribute.rta_len - RTA_LENGTH(0);
      if (attribute.rta_type == IFLA_IFNAME && payload_length > 0) {
        const auto* text = reinterpret_cast<const char*>(payload);
        link.name = std::string_view(text, strnlen(text, payload_length));
      } else if (attribute.rta_type == IFLA_MTU && payload_length >= sizeof(std::uint32_t)) {
        std::memcpy(&link.mtu, payload, sizeof link.mtu);
      }
      attribute_offset += RTA_ALIGN(attribute.rta_len);
    }
    handler(link);
  }
  return offset >= buffer.size() || buffer.size() - offset < sizeof(nlmsghdr);
}

int open_link_notification_socket() {
  const int fd = ::socket(AF_NETLINK, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, NETLINK_ROUTE);
  if (fd < 0) return -1;
  sockaddr_nl address{};
  address.nl_family = AF_NETLINK;
  address.nl_groups = RTMGRP_LINK;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const int saved = errno;
    ::close(fd);
    errno = saved;
    return -1;
  }
  return fd;
}

LinkSnapshot query_link(int socket_fd, std::string_view name) {
  LinkSnapshot snapshot;
  ifreq request{};
  if (name.empty() || name.size() >= sizeof request.ifr_name) return snapshot;
  std::memcpy(request.ifr_name, name.data(), name.size());
  if (::ioctl(socket_fd, SIOCGIFINDEX, &request) != 0) return snapshot;
  snapshot.exists = true;
  snapshot.index = request.ifr_ifindex;
  if (::ioctl(socket_fd, SIOCGIFFLAGS, &request) == 0) {
    snapshot.flags = static_cast<std::uint16_t>(request.ifr_flags);
  }
  if (::ioctl(socket_fd, SIOCGIFMTU, &request) == 0 && request.ifr_mtu > 0) {
    snapshot.mtu = static_cast<std::uint32_t>(request.ifr_mtu);
  }
  if (::ioctl(socket_fd, SIOCGIFHWADDR, &request) == 0) {
    snapshot.type = request.ifr_hwaddr.sa_family;
  }
  return snapshot;
}

}  // namespace hilemu::can_io
