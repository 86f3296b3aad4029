#pragma once
// One SocketCAN interface (vcan0, can0, ...) as a bus the real-time loop can use without ever
// blocking or allocating: classic CAN and CAN FD over a raw socket, driven by Boost.Asio.
//
// Threading contract (two threads, each side's calls from one thread only):
//
//   I/O thread    runs the boost::asio::io_context given to the constructor. It reads frames with
//                 recvmmsg() in batches when the socket is readable (no polling loop), stamps them with
//                 the kernel's receive time, and pushes them into the receive queue; it watches the
//                 interface over rtnetlink and rebinds when it returns; it retries frames the kernel
//                 pushed back; it turns error frames, link changes and losses into events.
//   RT thread     once per tick: receive()/try_receive() to drain the receive queue, send() for
//                 each output frame, try_pop_event() for the events. These never block, never
//                 allocate, and take no lock: the queues are bounded single-producer/single-consumer
//                 lock-free rings (boost::lockfree::spsc_queue), sized once at construction.
//   any thread    statistics(), link_state(), fd_capable(): atomic reads.
//
// send() writes the frame straight to the non-blocking socket. Only when the kernel pushes back
// (ENOBUFS: the device queue is full; EAGAIN: the socket send buffer is full) does the frame go to
// the bounded retry queue, which the I/O thread flushes in order: on EAGAIN when the socket becomes
// writable again, on ENOBUFS after `retry_interval` (the socket stays "writable" then, so waiting for
// writability would spin). While frames wait there, later frames queue behind them, so the bus
// never reorders. A frame is dropped only when that queue is full, or when the link is not up (an
// output frame kept until the link returns would be stale); each drop is counted and reported as an
// event.
//
// Events reach the application two ways, both fed by the I/O thread: a bounded event queue for the
// RT thread (try_pop_event), and an optional callback run on the I/O thread (BusOptions). Error and
// link events are also logged (spdlog). Every event that does not fit in the queue is still counted
// (BusStatistics::events_dropped), and every lost frame is counted by where it was lost.
//
// Lifetime: construct the bus before the I/O thread runs the io_context (or on that thread);
// destroy it on the I/O thread or after that thread has stopped running the io_context, and after
// the RT thread has stopped calling it. The io_context must outlive the bus.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <boost/asio/io_context.hpp>

#include "can_io/bus_event.hpp"
#include "can_io/bus_statistics.hpp"
#include "can_io/id_filter.hpp"
#include "can/timed_frame.hpp"
#include "can/frame.hpp"

namespace spdlog {
class logger;
}

namespace hilemu::can_io {

// Every error class of linux/can/error.h (CAN_ERR_MASK).
inline constexpr std::uint32_t all_error_classes = 0x1FFFFFFFU;

struct BusOptions {
  std::string interface = "vcan0";
  bool fd = true;                                // CAN_RAW_FD_FRAMES: receive FD frames, allow sending them
  std::vector<IdFilter> filters;                 // kernel id filters; empty: receive every frame
  bool receive = true;                           // false: receive no data frames at all (send-only bus)
  std::uint32_t error_mask = all_error_classes;  // error classes surfaced as events (0: none)
  bool loopback = true;                          // CAN_RAW_LOOPBACK: other sockets on this host see our frames
  bool receive_own_messages = false;             // CAN_RAW_RECV_OWN_MSGS: our own frames come back (origin own)

  std::size_t receive_queue_capacity = 4096;  // frames the RT thread may leave undrained
  std::size_t send_queue_capacity = 1024;     // frames waiting for the kernel after a push-back
  std::size_t event_queue_capacity = 256;
  std::size_t receive_batch = 32;  // frames per recvmmsg() call
  int receive_buffer_bytes = 0;    // SO_RCVBUF (SO_RCVBUFFORCE when permitted); 0: kernel default
  int send_buffer_bytes = 0;       // SO_SNDBUF; 0: kernel default

  std::chrono::microseconds retry_interval{1000};       // retry after ENOBUFS
  std::chrono::milliseconds link_check_interval{1000};  // safety-net re-check besides rtnetlink
  bool require_interface = true;                        // at start: throw if absent (false: wait for it to appear)

  std::function<void(const BusEvent&)> event_handler;  // runs on the I/O thread; may be empty
  std::shared_ptr<spdlog::logger> logger;              // empty: spdlog's default logger
};

enum class SendStatus : std::uint8_t {
  sent,                // the kernel accepted the frame
  queued,              // the kernel pushed back (or earlier frames wait): the I/O thread sends it
  dropped_queue_full,  // pushed back and the retry queue is full: dropped, counted, reported
  dropped_link_down,   // the link is down or absent: dropped, counted, reported
  invalid_frame,       // not a valid CAN frame (identifier, length, flags): counted, reported
  not_fd_capable,      // an FD frame, but the bus (BusOptions::fd) or the interface (MTU) is classic
  rejected,            // the kernel refused it for another reason: counted, reported with errno
};

// How many statuses there are, for arrays indexed by status; it follows the last enumerator (a new
// status goes before this line and moves it; socketcan_bus.cpp checks every status below it has a
// name).
inline constexpr std::size_t send_status_count = static_cast<std::size_t>(SendStatus::rejected) + 1;

const char* to_string(SendStatus status);

class SocketCanBus {
 public:
  // Opens and binds the socket. Throws TransportError with a message naming the interface when
  // SocketCAN is missing, the interface is absent (with require_interface) or not a CAN interface,
  // or an option is out of range.
  SocketCanBus(boost::asio::io_context& io, BusOptions options);
  ~SocketCanBus();
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  // RT thread -----------------------------------------------------------------------------------
  // `error_frame`: send it as an error frame (kernel_frame.hpp), e.g. an injected fault.
  SendStatus send(const Frame& frame, bool error_frame = false) noexcept;
  bool try_receive(can::TimedFrame& frame) noexcept;
  std::size_t receive(std::span<can::TimedFrame> frames) noexcept;  // returns how many were filled
  bool try_pop_event(BusEvent& event) noexcept;

  // Any thread ----------------------------------------------------------------------------------
  BusStatistics statistics() const noexcept;
  LinkState link_state() const noexcept;
  bool fd_capable() const noexcept;  // FD enabled and the interface MTU is CANFD_MTU
  const std::string& interface_name() const noexcept;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;  // shared with the pending asynchronous handlers
};

}  // namespace hilemu::can_io
