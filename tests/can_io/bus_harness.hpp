#pragma once
// A SocketCanBus with its I/O thread, seen from the real-time side: the test thread plays the RT
// thread (it alone sends, drains frames and pops events), as the application's loop will.

#include <algorithm>
#include <memory>
#include <optional>
#include <vector>

#include <boost/asio/io_context.hpp>

#include "can_io/socketcan_bus.hpp"
#include "tests/can_io/vcan_support.hpp"

namespace hilemu::can_io::testing {

inline BusOptions options_for(const std::string& interface) {
  BusOptions options;
  options.interface = interface;
  return options;
}

class BusHarness {
 public:
  explicit BusHarness(BusOptions options, bool start_io_thread = true)
      : bus(std::make_unique<SocketCanBus>(io, std::move(options))) {
    if (start_io_thread) start();
  }
  ~BusHarness() {
    thread.reset();  // stop the I/O thread before the bus goes, as the contract asks
    bus.reset();
  }

  void start() { thread.emplace(io); }

  void drain_events() {
    BusEvent event;
    while (bus->try_pop_event(event)) events.push_back(event);
  }

  std::size_t event_count(BusEventKind kind) const {
    return static_cast<std::size_t>(
        std::count_if(events.begin(), events.end(), [kind](const BusEvent& event) { return event.kind == kind; }));
  }

  std::uint64_t counted_in_events(BusEventKind kind) const {
    std::uint64_t total = 0;
    for (const BusEvent& event : events) {
      if (event.kind == kind) total += event.count;
    }
    return total;
  }

  bool wait_for_event(BusEventKind kind, std::size_t occurrences = 1) {
    return wait_until([&] {
      drain_events();
      return event_count(kind) >= occurrences;
    });
  }

  // Drains received frames until `count` have arrived (or the timeout passes).
  std::vector<can::TimedFrame> receive(std::size_t count, std::chrono::milliseconds timeout = generous_timeout) {
    std::vector<can::TimedFrame> frames;
    wait_until(
        [&] {
          can::TimedFrame frame;
          while (frames.size() < count && bus->try_receive(frame)) frames.push_back(frame);
          return frames.size() >= count;
        },
        timeout);
    return frames;
  }

  std::optional<can::TimedFrame> receive_one(std::chrono::milliseconds timeout = generous_timeout) {
    auto frames = receive(1, timeout);
    if (frames.empty()) return std::nullopt;
    return frames.front();
  }

  boost::asio::io_context io;
  std::unique_ptr<SocketCanBus> bus;
  std::optional<IoThread> thread;
  std::vector<BusEvent> events;
};

// Skips a test that must create or change interfaces when this process may not.
#define HILEMU_REQUIRE_LINK_ADMIN()                                                                \
  do {                                                                                             \
    if (!::hilemu::can_io::testing::can_administer_links()) {                                      \
      GTEST_SKIP() << "needs CAP_NET_ADMIN to create and change vcan interfaces (run as root, or " \
                      "through tools/vcan-vm)";                                                    \
    }                                                                                              \
  } while (false)

}  // namespace hilemu::can_io::testing
