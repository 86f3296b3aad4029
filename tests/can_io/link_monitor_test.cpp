// rtnetlink link announcements, built by hand the way the kernel lays them out.

#include "can_io/link_monitor.hpp"

#include <net/if.h>

#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>

namespace hilemu::can_io {
namespace {

void append_attribute(std::vector<std::uint8_t>& message, std::uint16_t type, const void* data, std::size_t size) {
  rtattr attribute{};
  attribute.rta_len = static_cast<std::uint16_t>(RTA_LENGTH(size));
  attribute.rta_type = type;
  const std::size_t start = message.size();
  message.resize(start + RTA_SPACE(size));
  std::memcpy(message.data() + start, &attribute, sizeof attribute);
  std::memcpy(message.data() + start + RTA_LENGTH(0), data, size);
}

std::vector<std::uint8_t> link_message(std::uint16_t type, int index, unsigned flags, const std::string& name,
                                       std::uint32_t mtu) {
  std::vector<std::uint8_t> message(NLMSG_LENGTH(sizeof(ifinfomsg)));
  ifinfomsg info{};
  info.ifi_family = AF_UNSPEC;
  info.ifi_type = 280;
  info.ifi_index = index;
  info.ifi_flags = flags;
  std::memcpy(message.data() + NLMSG_HDRLEN, &info, sizeof info);
  message.resize(NLMSG_ALIGN(message.size()));
  append_attribute(message, IFLA_IFNAME, name.c_str(), name.size() + 1);
  append_attribute(message, IFLA_MTU, &mtu, sizeof mtu);
  nlmsghdr header{};
  header.nlmsg_len = static_cast<std::uint32_t>(message.size());
  header.nlmsg_type = type;
  std::memcpy(message.data(), &header, sizeof header);
  return message;
}

std::vector<LinkMessage> parse(const std::vector<std::uint8_t>& buffer, bool* well_formed = nullptr,
                               std::vector<std::string>* names = nullptr) {
  std::vector<LinkMessage> messages;
  const bool result = parse_link_messages(buffer, [&](const LinkMessage& message) {
    messages.push_back(message);
    if (names != nullptr) names->emplace_back(message.name);
  });
  if (well_formed != nullptr) *well_formed = result;
  return messages;
}

TEST(LinkMonitor, NewAndDeletedLinksInOneBufferAreAllDelivered) {
  auto buffer = link_message(RTM_NEWLINK, 7, IFF_UP | IFF_RUNNING, "vcan0", 72);
  const auto removal = link_message(RTM_DELLINK, 7, 0, "vcan0", 72);
  buffer.insert(buffer.end(), removal.begin(), removal.end());
  bool well_formed = false;
  std::vector<std::string> names;
  const auto messages = parse(buffer, &well_formed, &names);
  ASSERT_TRUE(well_formed);
  ASSERT_EQ(messages.size(), 2U);
  EXPECT_FALSE(messages[0].removed);
  EXPECT_EQ(messages[0].index, 7);
  EXPECT_EQ(names[0], "vcan0");
  EXPECT_EQ(messages[0].mtu, 72U);
  EXPECT_EQ(messages[0].type, 280);
  EXPECT_TRUE(link_is_running(messages[0].flags));
  EXPECT_TRUE(messages[1].removed);
}

TEST(LinkMonitor, UpWithoutRunningIsNotRunningLikeACanControllerInBusOff) {
  EXPECT_FALSE(link_is_running(IFF_UP));
  EXPECT_FALSE(link_is_running(IFF_RUNNING));
  EXPECT_TRUE(link_is_running(IFF_UP | IFF_RUNNING | IFF_NOARP));
}

TEST(LinkMonitor, OtherMessageTypesAreSkipped) {
  auto buffer = link_message(RTM_NEWADDR, 3, 0, "eth0", 1500);
  const auto link = link_message(RTM_NEWLINK, 4, IFF_UP, "can0", 16);
  buffer.insert(buffer.end(), link.begin(), link.end());
  const auto messages = parse(buffer);
  ASSERT_EQ(messages.size(), 1U);
  EXPECT_EQ(messages[0].index, 4);
}

TEST(LinkMonitor, TruncatedBufferIsReportedAfterTheCompleteMessages) {
  auto buffer = link_message(RTM_NEWLINK, 4, IFF_UP, "can0", 16);
  auto second = link_message(RTM_NEWLINK, 5, IFF_UP, "can1", 16);
  buffer.insert(buffer.end(), second.begin(), second.begin() + 20);  // cut inside the second
  bool well_formed = true;
  const auto messages = parse(buffer, &well_formed);
  EXPECT_FALSE(well_formed);
  ASSERT_EQ(messages.size(), 1U);
  EXPECT_EQ(messages[0].index, 4);
}

TEST(LinkMonitor, AttributeLongerThanItsMessageIsMalformed) {
  auto buffer = link_message(RTM_NEWLINK, 4, IFF_UP, "can0", 16);
  rtattr attribute{};
  const std::size_t first_attribute = NLMSG_ALIGN(NLMSG_LENGTH(sizeof(ifinfomsg)));
  std::memcpy(&attribute, buffer.data() + first_attribute, sizeof attribute);
  attribute.rta_len = 4000;
  std::memcpy(buffer.data() + first_attribute, &attribute, sizeof attribute);
  bool well_formed = true;
  EXPECT_TRUE(parse(buffer, &well_formed).empty());
  EXPECT_FALSE(well_formed);
}

TEST(LinkMonitor, NameWithoutTerminatorStopsAtTheAttributeEnd) {
  std::vector<std::uint8_t> message(NLMSG_ALIGN(NLMSG_LENGTH(sizeof(ifinfomsg))));
  append_attribute(message, IFLA_IFNAME, "abcd", 4);  // no NUL
  nlmsghdr header{};
  header.nlmsg_len = static_cast<std::uint32_t>(message.size());
  header.nlmsg_type = RTM_NEWLINK;
  std::memcpy(message.data(), &header, sizeof header);
  std::vector<std::string> names;
  parse(message, nullptr, &names);
  ASSERT_EQ(names.size(), 1U);
  EXPECT_EQ(names[0], "abcd");
}

}  // namespace
}  // namespace hilemu::can_io
