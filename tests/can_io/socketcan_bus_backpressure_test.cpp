// Back-pressure and losses on a real kernel (label `vcan`).
//
// vcan itself never pushes back: it has no queue (qdisc noqueue) and transmits instantly. A real
// CAN adapter pushes back when its hardware mailboxes and the device queue are full; the kernel then
// answers ENOBUFS (the qdisc dropped the frame) or EAGAIN (the socket's send buffer is full of frames
// still queued). A token-bucket qdisc (tc tbf) on a vcan interface reproduces exactly that: frames
// leave at a fixed rate, the queue holds a bounded number, and the kernel's answers are the real
// ones. Rates are low so that any sender, even under qemu's TCG, outruns them.

#include <algorithm>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "tests/can_io/bus_harness.hpp"

namespace hilemu::can_io {
namespace {

using namespace hilemu::can_io::testing;

constexpr std::uint32_t data_id = 0x321;

Frame numbered(unsigned sequence) {
  return make_frame(data_id, {static_cast<std::uint8_t>(sequence & 0xFF), static_cast<std::uint8_t>(sequence >> 8)});
}

unsigned sequence_of(const Frame& frame) { return frame.data[0] | (frame.data[1] << 8U); }

// Adds a token-bucket qdisc: `rate` frames' worth of bytes per second leave; `limit_bytes` wait.
void shape(const std::string& interface, const std::string& rate, unsigned limit_bytes) {
  ASSERT_EQ(shell(fmt::format("tc qdisc add dev {} root tbf rate {} burst 200 limit {}", interface, rate, limit_bytes)),
            0)
      << "tc (iproute2) and the sch_tbf module are needed";
}

std::vector<unsigned> receive_sequences(RawPeer& peer, std::size_t count) {
  std::vector<unsigned> sequences;
  while (sequences.size() < count) {
    const auto frame = peer.receive();
    if (!frame) break;
    if (frame->id == data_id) sequences.push_back(sequence_of(*frame));
  }
  return sequences;
}

TEST(SocketCanBusBackPressure, EnobufsFromAFullDeviceQueueIsRetriedInOrderWithoutLoss) {
  HILEMU_REQUIRE_LINK_ADMIN();
  ScratchInterface interface("hlm-bp-nobuf");
  shape(interface.name(), "16kbit", 160);  // 125 classic frames/s, 10 frames queued at most
  BusHarness harness(options_for(interface.name()));
  RawPeer peer(interface.name());
  peer.set_receive_buffer(1 << 20);

  constexpr unsigned count = 300;
  unsigned queued = 0;
  for (unsigned sequence = 0; sequence < count; ++sequence) {
    const SendStatus status = harness.bus->send(numbered(sequence));
    ASSERT_TRUE(status == SendStatus::sent || status == SendStatus::queued) << to_string(status);
    if (status == SendStatus::queued) ++queued;
  }
  EXPECT_GT(queued, 0U) << "the qdisc never pushed back";

  const auto sequences = receive_sequences(peer, count);
  ASSERT_EQ(sequences.size(), count);
  for (unsigned index = 0; index < count; ++index) ASSERT_EQ(sequences[index], index) << "reordered or lost";

  ASSERT_TRUE(wait_until([&] { return harness.bus->statistics().frames_sent == count; }));
  const auto statistics = harness.bus->statistics();
  EXPECT_GT(statistics.send_no_buffer, 0U) << "the kernel's push-back should have been ENOBUFS";
  EXPECT_EQ(statistics.frames_sent_after_retry, queued);
  EXPECT_EQ(statistics.send_queue_overflows, 0U);
  EXPECT_GE(statistics.send_queue_high_water, 1U);
  EXPECT_LE(statistics.send_queue_high_water, queued);
  fmt::print("back-pressure: {} of {} frames waited in the retry queue (at most {} at once), {} ENOBUFS answers\n",
             queued, count, statistics.send_queue_high_water, statistics.send_no_buffer);
}

TEST(SocketCanBusBackPressure, EagainFromAFullSocketBufferWaitsForWritabilityAndLosesNothing) {
  HILEMU_REQUIRE_LINK_ADMIN();
  ScratchInterface interface("hlm-bp-again");
  shape(interface.name(), "16kbit", 1000000);  // the qdisc would hold everything ...
  BusOptions options = options_for(interface.name());
  options.send_buffer_bytes = 1;  // ... but the socket may have only a few frames in flight
  BusHarness harness(options);
  RawPeer peer(interface.name());
  peer.set_receive_buffer(1 << 20);

  constexpr unsigned count = 200;
  for (unsigned sequence = 0; sequence < count; ++sequence) {
    const SendStatus status = harness.bus->send(numbered(sequence));
    ASSERT_TRUE(status == SendStatus::sent || status == SendStatus::queued) << to_string(status);
  }
  const auto sequences = receive_sequences(peer, count);
  ASSERT_EQ(sequences.size(), count);
  for (unsigned index = 0; index < count; ++index) ASSERT_EQ(sequences[index], index) << "reordered or lost";

  ASSERT_TRUE(wait_until([&] { return harness.bus->statistics().frames_sent == count; }));
  const auto statistics = harness.bus->statistics();
  EXPECT_GT(statistics.send_would_block, 0U) << "the kernel's push-back should have been EAGAIN";
  EXPECT_EQ(statistics.send_queue_overflows, 0U);
}

TEST(SocketCanBusBackPressure, FullRetryQueueDropsTheNewestFramesCountsAndReportsThem) {
  HILEMU_REQUIRE_LINK_ADMIN();
  ScratchInterface interface("hlm-bp-full");
  shape(interface.name(), "16kbit", 160);
  BusOptions options = options_for(interface.name());
  options.send_queue_capacity = 16;
  BusHarness harness(options);
  RawPeer peer(interface.name());
  peer.set_receive_buffer(1 << 20);

  constexpr unsigned count = 200;
  std::vector<unsigned> accepted;
  unsigned dropped = 0;
  for (unsigned sequence = 0; sequence < count; ++sequence) {
    const SendStatus status = harness.bus->send(numbered(sequence));
    if (status == SendStatus::sent || status == SendStatus::queued) {
      accepted.push_back(sequence);
    } else {
      ASSERT_EQ(status, SendStatus::dropped_queue_full) << to_string(status);
      ++dropped;
    }
  }
  ASSERT_GT(dropped, 0U) << "a 16-frame queue should overflow against a 125 frames/s link";

  // Exactly the accepted frames arrive, in order; the dropped ones never do.
  const auto sequences = receive_sequences(peer, accepted.size());
  EXPECT_EQ(sequences, accepted);
  EXPECT_FALSE(peer.receive(std::chrono::milliseconds(300))) << "a dropped frame was sent after all";

  ASSERT_TRUE(wait_until([&] {
    harness.drain_events();
    return harness.counted_in_events(BusEventKind::send_queue_overflow) == dropped;
  })) << "the events account for "
      << harness.counted_in_events(BusEventKind::send_queue_overflow) << " of " << dropped << " drops";
  const auto statistics = harness.bus->statistics();
  EXPECT_EQ(statistics.send_queue_overflows, dropped);
  EXPECT_EQ(statistics.frames_sent, accepted.size());
}

TEST(SocketCanBusBackPressure, KernelReceiveDropsAreCountedExactlyAndReported) {
  HILEMU_REQUIRE_LINK_ADMIN();
  ScratchInterface interface("hlm-rx-drop");
  BusOptions options = options_for(interface.name());
  options.receive_buffer_bytes = 1;    // the kernel's minimum: a few frames
  BusHarness harness(options, false);  // the I/O thread stalls, as it would behind a slow system
  RawPeer peer(interface.name());
  constexpr unsigned flood = 50;
  for (unsigned sequence = 0; sequence < flood; ++sequence) peer.send(numbered(sequence));
  harness.start();
  peer.send(numbered(flood));  // the first frame after the losses carries the kernel's drop count

  ASSERT_TRUE(wait_until([&] {
    const auto statistics = harness.bus->statistics();
    return statistics.frames_received + statistics.kernel_receive_drops == flood + 1;
  })) << "received "
      << harness.bus->statistics().frames_received << ", dropped " << harness.bus->statistics().kernel_receive_drops;
  const auto statistics = harness.bus->statistics();
  EXPECT_GT(statistics.kernel_receive_drops, 0U);
  ASSERT_TRUE(wait_until([&] {
    harness.drain_events();
    return harness.counted_in_events(BusEventKind::kernel_receive_drops) == statistics.kernel_receive_drops;
  }));
}

TEST(SocketCanBusBackPressure, ReceiveQueueOverflowKeepsTheOldestFramesAndCountsTheRest) {
  HILEMU_REQUIRE_LINK_ADMIN();
  ScratchInterface interface("hlm-rx-full");
  BusOptions options = options_for(interface.name());
  options.receive_queue_capacity = 8;
  BusHarness harness(options);
  RawPeer peer(interface.name());
  constexpr unsigned flood = 50;
  for (unsigned sequence = 0; sequence < flood; ++sequence) peer.send(numbered(sequence));
  ASSERT_TRUE(wait_until([&] {
    const auto statistics = harness.bus->statistics();
    return statistics.frames_received + statistics.receive_queue_overflows == flood;
  }));
  EXPECT_EQ(harness.bus->statistics().frames_received, 8U);
  EXPECT_EQ(harness.bus->statistics().receive_queue_overflows, flood - 8);
  ASSERT_TRUE(wait_until([&] {
    harness.drain_events();
    return harness.counted_in_events(BusEventKind::receive_queue_overflow) == flood - 8;
  }));
  const auto frames = harness.receive(8);
  ASSERT_EQ(frames.size(), 8U);
  for (unsigned index = 0; index < 8; ++index) EXPECT_EQ(sequence_of(frames[index].frame), index);
}

}  // namespace
}  // namespace hilemu::can_io
