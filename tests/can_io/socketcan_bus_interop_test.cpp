// The bus against real peers on a real SocketCAN kernel (label `vcan`; tools/test runs these in the
// vcan VM): can-utils' cansend and candump, a python-can node, and plain raw sockets.

#include <linux/can.h>
#include <linux/can/error.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "can/candump_format.hpp"
#include "can_io/transport_error.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/can_io/bus_harness.hpp"

namespace hilemu::can_io {
namespace {

using namespace hilemu::can_io::testing;
using namespace std::chrono_literals;

std::chrono::nanoseconds now(clockid_t clock) {
  timespec time{};
  ::clock_gettime(clock, &time);
  return std::chrono::seconds(time.tv_sec) + std::chrono::nanoseconds(time.tv_nsec);
}

Frame sequence_frame(std::uint32_t id, unsigned sequence, bool fd = false) {
  return make_frame(id, {static_cast<std::uint8_t>(sequence & 0xFF), static_cast<std::uint8_t>(sequence >> 8)}, false,
                    fd);
}

TEST(SocketCanBusWithPeers, ClassicStandardExtendedAndRemoteFramesFromCansendArriveIntact) {
  BusHarness harness(options_for(test_interface()));
  const std::string interface = test_interface();
  ASSERT_EQ(
      shell(fmt::format("cansend {0} 123#DEADBEEF && cansend {0} 1ABCDE01#0102 && cansend {0} 321#R4", interface)), 0);
  const auto frames = harness.receive(3);
  ASSERT_EQ(frames.size(), 3U);

  EXPECT_EQ(frames[0].frame, make_frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF}));
  EXPECT_EQ(frames[1].frame, make_frame(0x1ABCDE01, {0x01, 0x02}, true));
  EXPECT_TRUE(frames[2].frame.remote);
  EXPECT_EQ(frames[2].frame.id, 0x321U);
  EXPECT_EQ(frames[2].frame.length, 4) << "a remote frame keeps the length it asks for";
  for (const can::TimedFrame& frame : frames) {
    EXPECT_EQ(frame.timestamp_source, can::TimestampSource::kernel);
    EXPECT_EQ(frame.origin, can::FrameOrigin::local) << "cansend is another socket on this host";
    EXPECT_FALSE(frame.frame.fd);
  }
}

TEST(SocketCanBusWithPeers, FdFramesFromCansendKeepLengthAndBitRateSwitch) {
  BusHarness harness(options_for(test_interface()));
  ASSERT_TRUE(harness.bus->fd_capable()) << "tools/vcan-vm creates interfaces with the CAN FD MTU";
  std::string payload;
  std::vector<std::uint8_t> bytes;
  for (unsigned index = 0; index < 64; ++index) {
    payload += fmt::format("{:02X}", index * 3 % 256);
    bytes.push_back(static_cast<std::uint8_t>(index * 3 % 256));
  }
  ASSERT_EQ(shell(fmt::format("cansend {0} 1A5##1{1} && cansend {0} 0AB##0{2}", test_interface(), payload,
                              payload.substr(0, 24))),
            0);
  const auto frames = harness.receive(2);
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_EQ(frames[0].frame, make_frame(0x1A5, bytes, false, true, true));
  EXPECT_EQ(frames[1].frame,
            make_frame(0x0AB, std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 12), false, true, false));
}

TEST(SocketCanBusWithPeers, SentClassicFdAndRemoteFramesReachCandumpUnchanged) {
  BusHarness harness(options_for(test_interface()));
  ChildProcess candump({"stdbuf", "-oL", "candump", "-L", test_interface()});
  // candump gives no sign that it is listening: send a marker until it shows one.
  const Frame marker = make_frame(0x7F0, {});
  bool listening = false;
  for (int attempt = 0; attempt < 200 && !listening; ++attempt) {
    ASSERT_EQ(harness.bus->send(marker), SendStatus::sent);
    listening = candump.read_line(100ms).has_value();
  }
  ASSERT_TRUE(listening) << "candump printed nothing";

  Frame remote = make_frame(0x4A1, {});
  remote.remote = true;
  remote.length = 2;
  const std::vector<Frame> sent = {make_frame(0x100, {1, 2, 3, 4, 5, 6, 7, 8}),
                                   make_frame(0x18DAF110, {0x02, 0x10, 0x03}, true), remote,
                                   make_frame(0x3C0, std::vector<std::uint8_t>(48, 0x5A), false, true, true),
                                   make_frame(0x1FFFFFFF, std::vector<std::uint8_t>(12, 0xC3), true, true, false)};
  for (const Frame& frame : sent) ASSERT_EQ(harness.bus->send(frame), SendStatus::sent);
  const Frame end = make_frame(0x7F1, {});
  ASSERT_EQ(harness.bus->send(end), SendStatus::sent);

  std::vector<Frame> dumped;
  while (auto line = candump.read_line()) {
    const can::CandumpParseResult parsed = can::parse_candump_line(*line);
    ASSERT_TRUE(parsed) << "unexpected candump line: " << *line << " (" << parsed.error << ")";
    const Frame& frame = parsed.record->frame;
    if (frame == marker) continue;
    if (frame == end) break;
    dumped.push_back(frame);
  }
  EXPECT_EQ(dumped, sent);
}

TEST(SocketCanBusWithPeers, PythonCanEcuAnswersClassicAndFdRequestsAndItsErrorFrameSurfaces) {
  BusOptions options = options_for(test_interface());
  options.filters = {IdFilter::exact(0x180), IdFilter::exact(0x181)};
  BusHarness harness(options);
  ChildProcess ecu({HILEMU_SYSTEM_PYTHON, HILEMU_SOURCE_DIR "/tests/can_io/python_can_peer.py", test_interface()});
  const auto ready = ecu.read_line(process_start_timeout);
  ASSERT_TRUE(ready && *ready == "ready")
      << "the python-can peer did not start (is python3-can installed for " << HILEMU_SYSTEM_PYTHON << "?)";

  constexpr unsigned requests = 20;
  for (unsigned index = 0; index < requests; ++index) {
    if (index % 2 == 0) {
      ASSERT_EQ(harness.bus->send(make_frame(0x100, {static_cast<std::uint8_t>(index), 1, 2, 3})), SendStatus::sent);
    } else {
      ASSERT_EQ(harness.bus->send(
                    make_frame(0x101, std::vector<std::uint8_t>(16, static_cast<std::uint8_t>(index)), false, true)),
                SendStatus::sent);
    }
    // One request at a time, like a tester: the answer to each is checked before the next.
    const auto answer = harness.receive_one();
    ASSERT_TRUE(answer) << "no answer to request " << index;
    if (index % 2 == 0) {
      EXPECT_EQ(answer->frame, make_frame(0x180, {3, 2, 1, static_cast<std::uint8_t>(index)}));
    } else {
      EXPECT_EQ(answer->frame, make_frame(0x181, std::vector<std::uint8_t>(16, static_cast<std::uint8_t>(index + 1)),
                                          false, true, true));
    }
  }

  // The error frame python-can sends (is_error_frame) reaches us through the kernel's error filter.
  ASSERT_EQ(harness.bus->send(make_frame(0x1FE, {})), SendStatus::sent);
  ASSERT_TRUE(harness.wait_for_event(BusEventKind::error_frame));
  const auto error = std::find_if(harness.events.begin(), harness.events.end(),
                                  [](const BusEvent& event) { return event.kind == BusEventKind::error_frame; });
  EXPECT_TRUE(error->error.bus_off());
  EXPECT_EQ(error->error.data[1], CAN_ERR_CRTL_TX_PASSIVE);
  EXPECT_EQ(error->error.transmit_error_counter(), 255);

  ASSERT_EQ(harness.bus->send(make_frame(0x1FF, {})), SendStatus::sent);
  EXPECT_EQ(ecu.read_line(), std::optional<std::string>(fmt::format("answered {}", requests)));
  EXPECT_EQ(ecu.wait(), 0);
}

TEST(SocketCanBusWithPeers, KernelTimestampsAreOrderedAndInsideTheSendReceiveWindow) {
  BusHarness harness(options_for(test_interface()));
  RawPeer peer(test_interface());
  const auto realtime_before = now(CLOCK_REALTIME);
  const auto monotonic_before = now(CLOCK_MONOTONIC);
  constexpr unsigned count = 100;
  for (unsigned index = 0; index < count; ++index) peer.send(sequence_frame(0x200, index));
  const auto frames = harness.receive(count);
  const auto realtime_after = now(CLOCK_REALTIME);
  const auto monotonic_after = now(CLOCK_MONOTONIC);
  ASSERT_EQ(frames.size(), count);

  // The kernel stamps each frame between our first write and our last read. The monotonic value is
  // converted through the clock offset sampled by the I/O thread; a generous slack keeps that check
  // about the clock and the unit, not about how fast qemu runs.
  constexpr auto conversion_slack = std::chrono::seconds(1);
  for (unsigned index = 0; index < count; ++index) {
    const can::TimedFrame& frame = frames[index];
    ASSERT_EQ(frame.timestamp_source, can::TimestampSource::kernel);
    EXPECT_GE(frame.time, realtime_before) << "frame " << index;
    EXPECT_LE(frame.time, realtime_after) << "frame " << index;
    EXPECT_GE(frame.monotonic_time, monotonic_before - conversion_slack) << "frame " << index;
    EXPECT_LE(frame.monotonic_time, monotonic_after + conversion_slack) << "frame " << index;
    EXPECT_EQ(frame.hardware_time.count(), 0) << "vcan has no hardware clock";
    if (index > 0) {
      EXPECT_GE(frame.time, frames[index - 1].time) << "frame " << index;
    }
  }
}

TEST(SocketCanBusWithPeers, KernelFiltersPassOnlyMatchingIdentifiersInTheirFormat) {
  BusOptions options = options_for(test_interface());
  options.filters = {IdFilter::exact(0x100), IdFilter{0x18FEF100, 0x1FFFFF00, true, false}};
  BusHarness harness(options);
  RawPeer peer(test_interface());
  peer.send(make_frame(0x101, {1}));             // other standard id
  peer.send(make_frame(0x100, {2}, true));       // same number, extended: another message
  peer.send(make_frame(0x18FEF2AB, {3}, true));  // other parameter group
  peer.send(make_frame(0x18FEF1AB, {4}, true));  // passes
  peer.send(make_frame(0x100, {5}));             // passes
  peer.send(make_frame(0x18FEF100, {6}, true));  // passes
  const auto frames = harness.receive(3);
  ASSERT_EQ(frames.size(), 3U);
  EXPECT_EQ(frames[0].frame, make_frame(0x18FEF1AB, {4}, true));
  EXPECT_EQ(frames[1].frame, make_frame(0x100, {5}));
  EXPECT_EQ(frames[2].frame, make_frame(0x18FEF100, {6}, true));
  can::TimedFrame extra;
  EXPECT_FALSE(harness.bus->try_receive(extra)) << "frames arrive in order, so nothing can follow the last";
}

TEST(SocketCanBusWithPeers, InvertedFilterPassesEverythingButItsIdentifier) {
  BusOptions options = options_for(test_interface());
  IdFilter noisy = IdFilter::exact(0x7DF);
  noisy.invert = true;
  options.filters = {noisy};
  BusHarness harness(options);
  RawPeer peer(test_interface());
  peer.send(make_frame(0x7DF, {1}));
  peer.send(make_frame(0x7E0, {2}));
  const auto frame = harness.receive_one();
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->frame, make_frame(0x7E0, {2}));
}

TEST(SocketCanBusWithPeers, SendOnlyBusReceivesNothingYetItsFramesGoOut) {
  BusOptions send_only = options_for(test_interface());
  send_only.receive = false;
  BusHarness sender(send_only);
  BusHarness listener(options_for(test_interface()));
  RawPeer peer(test_interface());
  peer.send(make_frame(0x55, {1}));
  ASSERT_EQ(sender.bus->send(make_frame(0x56, {2})), SendStatus::sent);
  const auto frames = listener.receive(2);
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_EQ(frames[1].frame, make_frame(0x56, {2}));
  EXPECT_EQ(sender.bus->statistics().frames_received, 0U);
}

TEST(SocketCanBusWithPeers, InjectedErrorFrameSurfacesAsADecodedEventNotAsAFrame) {
  // vcan has no controller, so it never generates error frames itself. A peer socket can send one
  // (CAN_ERR_FLAG in the id), and the kernel delivers it through the same error-class filter
  // (CAN_RAW_ERR_FILTER) a real driver's report goes through: the decoding and surfacing path is
  // real, only the origin is synthetic.
  BusHarness harness(options_for(test_interface()));
  RawPeer peer(test_interface());
  peer.send_raw(CAN_ERR_FLAG | CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_CNT,
                {0, CAN_ERR_CRTL_TX_PASSIVE, 0, 0, 0, 0, 255, 0});
  peer.send(make_frame(0x10, {1}));  // a data frame after it, to show both paths at once
  ASSERT_TRUE(harness.wait_for_event(BusEventKind::error_frame));
  const auto data = harness.receive_one();
  ASSERT_TRUE(data);
  EXPECT_EQ(data->frame, make_frame(0x10, {1}));

  const auto error = std::find_if(harness.events.begin(), harness.events.end(),
                                  [](const BusEvent& event) { return event.kind == BusEventKind::error_frame; });
  EXPECT_TRUE(error->error.bus_off());
  EXPECT_EQ(error->error.state(), ControllerState::bus_off);
  EXPECT_EQ(error->error.transmit_error_counter(), 255);
  EXPECT_EQ(describe(*error, test_interface()),
            test_interface() + ": error frame: bus-off; controller: tx error passive; error counters tx 255 rx 0");
  const auto statistics = harness.bus->statistics();
  EXPECT_EQ(statistics.error_frames_received, 1U);
  EXPECT_EQ(statistics.frames_received, 1U) << "the error frame must not be counted as data";
}

TEST(SocketCanBusWithPeers, ErrorMaskSelectsWhichErrorClassesArrive) {
  BusOptions bus_off_only = options_for(test_interface());
  bus_off_only.error_mask = CAN_ERR_BUSOFF;
  BusOptions no_errors = options_for(test_interface());
  no_errors.error_mask = 0;
  BusHarness selective(bus_off_only);
  BusHarness silent(no_errors);
  RawPeer peer(test_interface());
  peer.send_raw(CAN_ERR_FLAG | CAN_ERR_CRTL, {0, CAN_ERR_CRTL_RX_WARNING, 0, 0, 0, 0, 0, 0});
  peer.send_raw(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {0, 0, 0, 0, 0, 0, 0, 0});
  peer.send(make_frame(0x11, {}));
  // Frames arrive in order: once the last data frame is in, every earlier error frame was decided.
  ASSERT_TRUE(selective.receive_one());
  ASSERT_TRUE(silent.receive_one());
  selective.drain_events();
  silent.drain_events();
  ASSERT_EQ(selective.event_count(BusEventKind::error_frame), 1U);
  EXPECT_TRUE(selective.events.front().error.bus_off());
  EXPECT_EQ(silent.event_count(BusEventKind::error_frame), 0U);
}

TEST(SocketCanBusWithPeers, OwnFramesReturnOnlyWhenAskedAndLoopbackReachesOtherLocalSockets) {
  BusOptions echoing = options_for(test_interface());
  echoing.receive_own_messages = true;
  BusOptions quiet = options_for(test_interface());
  quiet.loopback = false;
  BusHarness own(echoing);
  BusHarness other(options_for(test_interface()));
  BusHarness unlooped(quiet);

  ASSERT_EQ(own.bus->send(make_frame(0x222, {1})), SendStatus::sent);
  const auto echoed = own.receive_one();
  ASSERT_TRUE(echoed);
  EXPECT_EQ(echoed->frame, make_frame(0x222, {1}));
  EXPECT_EQ(echoed->origin, can::FrameOrigin::own);
  const auto seen = other.receive_one();
  ASSERT_TRUE(seen);
  EXPECT_EQ(seen->origin, can::FrameOrigin::local);

  // Without loopback, local sockets never see the frame; the marker after it shows the wait is over.
  ASSERT_EQ(unlooped.bus->send(make_frame(0x333, {2})), SendStatus::sent);
  ASSERT_EQ(own.bus->send(make_frame(0x334, {3})), SendStatus::sent);
  const auto next = other.receive_one();
  ASSERT_TRUE(next);
  EXPECT_EQ(next->frame, make_frame(0x334, {3}));
}

TEST(SocketCanBusWithPeers, RealTimeSideNeverAllocates) {
  BusHarness harness(options_for(test_interface()));
  RawPeer peer(test_interface());
  const Frame frame = make_frame(0x600, {1, 2, 3, 4, 5, 6, 7, 8});
  const Frame fd_frame = make_frame(0x601, std::vector<std::uint8_t>(64, 7), false, true, true);
  can::TimedFrame received[8];
  BusEvent event;
  // Warm up, then count this thread's allocations over many ticks' worth of calls while a peer
  // keeps frames coming in.
  peer.send(frame);
  ASSERT_TRUE(harness.receive_one());
  ASSERT_EQ(harness.bus->send(frame), SendStatus::sent);
  std::size_t frames_drained = 0;
  test_support::AllocationCounter counter;
  for (int tick = 0; tick < 500; ++tick) {
    peer.send(fd_frame);
    harness.bus->send(tick % 2 == 0 ? frame : fd_frame);
    frames_drained += harness.bus->receive(received);
    harness.bus->try_pop_event(event);
    (void)harness.bus->statistics();
    (void)harness.bus->link_state();
  }
  const std::size_t allocations = counter.allocations();
  EXPECT_EQ(allocations, 0U);
  EXPECT_GT(frames_drained, 0U) << "the receive path was not exercised";
  EXPECT_EQ(harness.bus->statistics().frames_sent, 501U);
}

TEST(SocketCanBusWithPeers, PendingFramesAreReadInBatches) {
  BusOptions options = options_for(test_interface());
  options.receive_buffer_bytes = 1 << 21;  // room for every frame while the I/O thread is stopped
  options.filters = {IdFilter::exact(0x300)};
  BusHarness harness(options, false);
  RawPeer peer(test_interface());
  constexpr unsigned count = 320;
  for (unsigned index = 0; index < count; ++index) peer.send(sequence_frame(0x300, index));
  harness.start();
  const auto frames = harness.receive(count);
  ASSERT_EQ(frames.size(), count);
  const auto statistics = harness.bus->statistics();
  EXPECT_EQ(statistics.kernel_receive_drops, 0U);
  // 320 frames waiting and 32 per recvmmsg(): about ten calls. One call per frame would be 320.
  EXPECT_LE(statistics.receive_batches, count / 8) << "frames were not read in batches";
}

TEST(SocketCanBus, MissingInterfaceIsAClearErrorNamingIt) {
  boost::asio::io_context io;
  try {
    SocketCanBus bus(io, options_for("hilemu-none0"));
    FAIL() << "no error for a missing interface";
  } catch (const TransportError& error) {
    EXPECT_NE(std::string(error.what()).find("hilemu-none0: no such network interface"), std::string::npos)
        << error.what();
  }
}

TEST(SocketCanBus, NonCanInterfaceIsRefused) {
  boost::asio::io_context io;
  try {
    SocketCanBus bus(io, options_for("lo"));
    FAIL() << "no error for the loopback interface";
  } catch (const TransportError& error) {
    EXPECT_NE(std::string(error.what()).find("lo: not a CAN interface"), std::string::npos) << error.what();
  }
}

TEST(SocketCanBus, OptionsOutOfRangeAreRefusedBeforeAnythingOpens) {
  boost::asio::io_context io;
  BusOptions long_name = options_for("an-interface-name-too-long");
  EXPECT_THROW(SocketCanBus(io, long_name), TransportError);
  BusOptions no_batch = options_for(test_interface());
  no_batch.receive_batch = 0;
  EXPECT_THROW(SocketCanBus(io, no_batch), TransportError);
  BusOptions no_queue = options_for(test_interface());
  no_queue.send_queue_capacity = 0;
  EXPECT_THROW(SocketCanBus(io, no_queue), TransportError);
  BusOptions too_many_filters = options_for(test_interface());
  too_many_filters.filters.resize(513);
  EXPECT_THROW(SocketCanBus(io, too_many_filters), TransportError);
}

TEST(SocketCanBus, InvalidFramesAreRefusedCountedAndReported) {
  BusHarness harness(options_for(test_interface()));
  EXPECT_EQ(harness.bus->send(make_frame(0x800, {})), SendStatus::invalid_frame);
  Frame long_classic = make_frame(0x10, {});
  long_classic.length = 9;
  EXPECT_EQ(harness.bus->send(long_classic), SendStatus::invalid_frame);
  EXPECT_TRUE(wait_until([&] {
    harness.drain_events();
    return harness.counted_in_events(BusEventKind::invalid_frames) == 2;
  }));
  EXPECT_EQ(harness.bus->statistics().send_invalid, 2U);
  EXPECT_EQ(harness.events.back().frame_id, 0x10U) << "the event names the last refused frame";
}

}  // namespace
}  // namespace hilemu::can_io
