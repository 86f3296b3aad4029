#include "can_io/socketcan_bus.hpp"

#include <net/if.h>  // before the linux/ headers: glibc's and the kernel's if.h coexist only that way

#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <exception>
#include <optional>

#include <boost/asio/posix/stream_descriptor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/lockfree/spsc_queue.hpp>
#include <fmt/format.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <linux/errqueue.h>
#include <linux/net_tstamp.h>
#include <linux/sock_diag.h>
#include <spdlog/logger.h>
#include <spdlog/spdlog.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include "can/interface_name.hpp"
#include "can_io/bus_event_log.hpp"
#include "can_io/error_frame.hpp"
#include "can_io/kernel_frame.hpp"
#include "can_io/link_monitor.hpp"
#include "can_io/transport_error.hpp"

namespace hilemu::can_io {
namespace {

using boost::asio::posix::stream_descriptor;
using std::chrono::nanoseconds;

constexpr std::uint16_t arphrd_can = 280;  // ARPHRD_CAN (linux/if_arp.h clashes with net/if.h)
constexpr std::size_t max_receive_batch = 1024;
constexpr int receive_rounds_per_wakeup = 8;  // then yield to the other handlers of the io_context

nanoseconds clock_now(clockid_t clock) noexcept {
  timespec now{};
  ::clock_gettime(clock, &now);
  return std::chrono::seconds(now.tv_sec) + nanoseconds(now.tv_nsec);
}

// The offset between the two clocks, read with the realtime sample between two monotonic ones so
// that a preemption between the reads shows as a wider bracket, whose middle is taken.
nanoseconds realtime_minus_monotonic() noexcept {
  const nanoseconds before = clock_now(CLOCK_MONOTONIC);
  const nanoseconds realtime = clock_now(CLOCK_REALTIME);
  const nanoseconds after = clock_now(CLOCK_MONOTONIC);
  return realtime - (before + (after - before) / 2);
}

nanoseconds to_nanoseconds(const timespec& time) noexcept {
  return std::chrono::seconds(time.tv_sec) + nanoseconds(time.tv_nsec);
}

// A counter one or two threads add to and any thread reads.
class Counter {
 public:
  void add(std::uint64_t amount = 1) noexcept { value_.fetch_add(amount, std::memory_order_relaxed); }
  std::uint64_t load() const noexcept { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::uint64_t> value_{0};
};

// A frame encoded for write(), as the retry queue keeps it.
struct OutgoingFrame {
  canfd_frame kernel;
  std::uint8_t size;
};

// Room for the control messages of one received frame: the timestamps and the drop counter.
struct alignas(cmsghdr) ControlBuffer {
  std::array<std::uint8_t, CMSG_SPACE(sizeof(scm_timestamping)) + CMSG_SPACE(sizeof(std::uint32_t)) + 64> bytes;
};

BusEvent make_event(BusEventKind kind, std::uint64_t count = 0) {
  BusEvent event;
  event.kind = kind;
  event.monotonic_time = clock_now(CLOCK_MONOTONIC);
  event.count = count;
  return event;
}

bool link_gone_error(int error) { return error == ENETDOWN || error == ENODEV || error == ENXIO; }

void set_option(int fd, int level, int name, const void* value, socklen_t size, const std::string& what) {
  if (::setsockopt(fd, level, name, value, size) != 0) {
    throw TransportError(fmt::format("{}: {}", what, std::strerror(errno)));
  }
}

constexpr const char* name_of(SendStatus status) {
  switch (status) {
    case SendStatus::sent:
      return "sent";
    case SendStatus::queued:
      return "queued";
    case SendStatus::dropped_queue_full:
      return "dropped: retry queue full";
    case SendStatus::dropped_link_down:
      return "dropped: link down";
    case SendStatus::invalid_frame:
      return "invalid frame";
    case SendStatus::not_fd_capable:
      return "not FD capable";
    case SendStatus::rejected:
      return "rejected by the kernel";
  }
  return nullptr;
}

// send_status_count follows the last status: every status below it has a name, the value at it none.
static_assert(name_of(static_cast<SendStatus>(send_status_count - 1)) != nullptr);
static_assert(name_of(static_cast<SendStatus>(send_status_count)) == nullptr);

}  // namespace

const char* to_string(SendStatus status) {
  const char* name = name_of(status);
  return name != nullptr ? name : "unknown";
}

const char* to_string(LinkState state) {
  switch (state) {
    case LinkState::up:
      return "up";
    case LinkState::down:
      return "down";
    case LinkState::absent:
      return "absent";
  }
  return "unknown";
}

struct SocketCanBus::Impl : std::enable_shared_from_this<Impl> {
  Impl(boost::asio::io_context& io, BusOptions bus_options);

  void start();
  void close();

  // RT thread
  SendStatus send(const Frame& frame, bool error_frame) noexcept;
  SendStatus enqueue(const OutgoingFrame& outgoing) noexcept;
  void wake_io_thread() noexcept;

  // I/O thread
  void wait_readable();
  void on_readable();
  void handle_message(const canfd_frame& kernel, std::size_t size, msghdr& header,
                      nanoseconds realtime_minus_monotonic);
  void note_kernel_drops(std::uint32_t cumulative);
  void wait_link_messages();
  void on_link_messages();
  void on_link_message(const LinkMessage& message);
  void wait_wakeup();
  void schedule_check();
  void check_link_now();
  void update_link(int index, std::uint32_t flags, std::uint32_t mtu, std::uint16_t type);
  bool attach(int index);
  void set_link_state(LinkState state);
  void flush_send_queue();
  void drop_send_queue();
  void report_counters();
  void emit(BusEvent event);
  void log_lines(const std::vector<BusLogLine>& lines);

  BusOptions options;
  std::shared_ptr<spdlog::logger> logger;
  std::vector<can_filter> kernel_filters;
  int can_fd = -1;
  int netlink_fd = -1;
  int wakeup_fd = -1;
  stream_descriptor can_descriptor;
  stream_descriptor netlink_descriptor;
  stream_descriptor wakeup_descriptor;
  boost::asio::steady_timer retry_timer;
  boost::asio::steady_timer check_timer;
  bool closed = false;

  // Queues: receive (I/O -> RT), send retries (RT -> I/O), events (I/O -> RT).
  boost::lockfree::spsc_queue<can::TimedFrame> receive_queue;
  boost::lockfree::spsc_queue<OutgoingFrame> send_queue;
  boost::lockfree::spsc_queue<BusEvent> event_queue;

  // Shared state
  std::atomic<LinkState> link_state{LinkState::absent};
  std::atomic<bool> interface_fd_capable{false};
  std::atomic<bool> wakeup_pending{false};
  std::atomic<bool> link_check_requested{false};
  std::atomic<std::uint32_t> last_problem_id{0};
  std::atomic<int> last_send_errno{0};

  Counter frames_received, error_frames_received, kernel_receive_drops, receive_queue_overflows, receive_batches,
      frames_sent, frames_sent_after_retry, send_no_buffer, send_would_block, send_queue_overflows,
      send_dropped_link_down, send_rejected, send_invalid, send_not_fd_capable, link_down_events, link_removed_events,
      reattachments, events_dropped, warnings_suppressed;
  std::atomic<std::uint64_t> send_queue_high_water{0};

  // I/O thread state
  int bound_index = 0;
  bool attached_once = false;
  bool waiting_writable = false;
  bool retry_timer_armed = false;
  bool wrong_type_reported = false;
  std::uint32_t last_kernel_drop_count = 0;
  std::optional<BusEventLog> event_log;  // made once the link state at start is known
  struct Reported {
    std::uint64_t send_queue_overflows = 0, send_dropped_link_down = 0, send_rejected = 0, send_invalid = 0,
                  send_not_fd_capable = 0;
  } reported;
  std::vector<mmsghdr> messages;
  std::vector<iovec> vectors;
  std::vector<canfd_frame> frames;
  std::vector<ControlBuffer> controls;
  std::array<std::uint8_t, 32768> netlink_buffer{};
};

SocketCanBus::Impl::Impl(boost::asio::io_context& io, BusOptions bus_options)
    : options(std::move(bus_options)),
      logger(options.logger ? options.logger : spdlog::default_logger()),
      can_descriptor(io),
      netlink_descriptor(io),
      wakeup_descriptor(io),
      retry_timer(io),
      check_timer(io),
      receive_queue(std::max<std::size_t>(options.receive_queue_capacity, 1)),
      send_queue(std::max<std::size_t>(options.send_queue_capacity, 1)),
      event_queue(std::max<std::size_t>(options.event_queue_capacity, 1)) {
  const std::string& name = options.interface;
  if (const auto problem = can::interface_name_problem(name)) {
    throw TransportError(fmt::format("CAN interface name '{}' {}", name, *problem));
  }
  if (options.receive_queue_capacity == 0 || options.send_queue_capacity == 0 || options.event_queue_capacity == 0) {
    throw TransportError(fmt::format("{}: queue capacities must be at least 1", name));
  }
  if (options.receive_batch == 0 || options.receive_batch > max_receive_batch) {
    throw TransportError(fmt::format("{}: receive_batch must be 1 to {}", name, max_receive_batch));
  }
  if (options.filters.size() > CAN_RAW_FILTER_MAX) {
    throw TransportError(fmt::format("{}: {} id filters given; the kernel takes at most {}", name,
                                     options.filters.size(), CAN_RAW_FILTER_MAX));
  }
  if (options.retry_interval.count() <= 0 || options.link_check_interval.count() <= 0) {
    throw TransportError(fmt::format("{}: retry_interval and link_check_interval must be positive", name));
  }
  if (options.receive_buffer_bytes < 0 || options.send_buffer_bytes < 0) {
    throw TransportError(fmt::format("{}: socket buffer sizes cannot be negative", name));
  }
  kernel_filters = to_kernel_filters(options.filters);
  if (kernel_filters.empty()) kernel_filters.push_back(can_filter{0, 0});  // everything

  can_fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (can_fd < 0) {
    const int error = errno;
    if (error == EAFNOSUPPORT || error == EPROTONOSUPPORT) {
      throw TransportError(
          fmt::format("{}: this kernel has no SocketCAN raw sockets (socket(PF_CAN, CAN_RAW): {}); load the "
                      "can and can_raw modules (modprobe can_raw), or run through tools/vcan-vm",
                      name, std::strerror(error)));
    }
    throw TransportError(fmt::format("{}: cannot open a CAN raw socket: {}", name, std::strerror(error)));
  }
  can_descriptor.assign(can_fd);  // owns the descriptor from here on

  const int enable = 1;
  const int loopback = options.loopback ? 1 : 0;
  const int own = options.receive_own_messages ? 1 : 0;
  if (options.fd) {
    set_option(can_fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &enable, sizeof enable,
               name + ": this kernel does not support CAN FD (CAN_RAW_FD_FRAMES)");
  }
  set_option(can_fd, SOL_CAN_RAW, CAN_RAW_LOOPBACK, &loopback, sizeof loopback, name + ": CAN_RAW_LOOPBACK");
  set_option(can_fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own, name + ": CAN_RAW_RECV_OWN_MSGS");
  const can_err_mask_t error_mask = options.error_mask & all_error_classes;
  set_option(can_fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &error_mask, sizeof error_mask, name + ": CAN_RAW_ERR_FILTER");
  // SO_TIMESTAMPING rather than SO_TIMESTAMPNS: the same software receive time, plus the
  // controller's hardware timestamp in the same message on adapters that take one.
  const int timestamping = SOF_TIMESTAMPING_RX_SOFTWARE | SOF_TIMESTAMPING_SOFTWARE | SOF_TIMESTAMPING_RX_HARDWARE |
                           SOF_TIMESTAMPING_RAW_HARDWARE;
  if (::setsockopt(can_fd, SOL_SOCKET, SO_TIMESTAMPING, &timestamping, sizeof timestamping) != 0) {
    logger->warn(
        "{}: no kernel receive timestamps (SO_TIMESTAMPING: {}); frames carry the I/O "
        "thread's read time instead",
        name, std::strerror(errno));
  }
  set_option(can_fd, SOL_SOCKET, SO_RXQ_OVFL, &enable, sizeof enable, name + ": SO_RXQ_OVFL");
  if (options.receive_buffer_bytes > 0) {
    const int bytes = options.receive_buffer_bytes;
    if (::setsockopt(can_fd, SOL_SOCKET, SO_RCVBUFFORCE, &bytes, sizeof bytes) != 0) {
      set_option(can_fd, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes, name + ": SO_RCVBUF");
    }
  }
  if (options.send_buffer_bytes > 0) {
    const int bytes = options.send_buffer_bytes;
    if (::setsockopt(can_fd, SOL_SOCKET, SO_SNDBUFFORCE, &bytes, sizeof bytes) != 0) {
      set_option(can_fd, SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes, name + ": SO_SNDBUF");
    }
  }

  netlink_fd = open_link_notification_socket();
  if (netlink_fd >= 0) {
    netlink_descriptor.assign(netlink_fd);
  } else {
    logger->warn("{}: no rtnetlink link notifications ({}); checking the interface every {} ms instead", name,
                 std::strerror(errno), options.link_check_interval.count());
  }
  wakeup_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wakeup_fd < 0) throw TransportError(fmt::format("{}: eventfd: {}", name, std::strerror(errno)));
  wakeup_descriptor.assign(wakeup_fd);

  const LinkSnapshot link = query_link(can_fd, name);
  if (!link.exists) {
    if (options.require_interface) {
      throw TransportError(
          fmt::format("{}: no such network interface (a virtual one: ip link add dev {} type vcan && ip link set "
                      "{} up; or run through tools/vcan-vm)",
                      name, name, name));
    }
    logger->warn("{}: no such interface yet; waiting for it to appear", name);
  } else {
    if (link.type != arphrd_can) {
      throw TransportError(
          fmt::format("{}: not a CAN interface (link type {}, CAN is {})", name, link.type, arphrd_can));
    }
    if (!attach(link.index)) {
      throw TransportError(
          fmt::format("{}: cannot set the filters and bind the CAN socket: {}", name, std::strerror(errno)));
    }
    attached_once = true;
    interface_fd_capable.store(options.fd && link.mtu == CANFD_MTU, std::memory_order_relaxed);
    link_state.store(link_is_running(link.flags) ? LinkState::up : LinkState::down, std::memory_order_release);
    logger->info("{}: attached (index {}, {}, link {})", name, link.index,
                 interface_fd_capable.load() ? "CAN FD" : "classic CAN", to_string(link_state.load()));
  }

  event_log.emplace(name, link_state.load(std::memory_order_relaxed) == LinkState::up,
                    BusEventLogOptions{.interval = options.link_check_interval});

  const std::size_t batch = options.receive_batch;
  messages.resize(batch);
  vectors.resize(batch);
  frames.resize(batch);
  controls.resize(batch);
  for (std::size_t index = 0; index < batch; ++index) {
    vectors[index] = iovec{&frames[index], sizeof(canfd_frame)};
    msghdr& header = messages[index].msg_hdr;
    header = msghdr{};
    header.msg_iov = &vectors[index];
    header.msg_iovlen = 1;
    header.msg_control = controls[index].bytes.data();
  }
}

void SocketCanBus::Impl::start() {
  wait_readable();
  wait_link_messages();
  wait_wakeup();
  schedule_check();
}

void SocketCanBus::Impl::close() {
  if (closed) return;
  closed = true;
  // The drops not reported yet go into the totals of the last lines (not as an event: the run is over).
  if (const std::uint64_t unreported = send_dropped_link_down.load() - reported.send_dropped_link_down;
      unreported > 0) {
    reported.send_dropped_link_down += unreported;
    log_lines(event_log->record(make_event(BusEventKind::send_dropped_link_down, unreported)));
  }
  log_lines(event_log->finish(clock_now(CLOCK_MONOTONIC)));
  boost::system::error_code ignored;
  retry_timer.cancel();
  check_timer.cancel();
  can_descriptor.close(ignored);
  netlink_descriptor.close(ignored);
  wakeup_descriptor.close(ignored);
}

// ------------------------------------------------------------------------------------------------
// RT thread

SendStatus SocketCanBus::Impl::send(const Frame& frame, bool error_frame) noexcept {
  OutgoingFrame outgoing;
  std::size_t size = 0;
  if (encode_kernel_frame(frame, outgoing.kernel, size, error_frame) != EncodeStatus::ok) {
    send_invalid.add();
    last_problem_id.store(frame.id, std::memory_order_relaxed);
    wake_io_thread();
    return SendStatus::invalid_frame;
  }
  if (frame.fd && !interface_fd_capable.load(std::memory_order_relaxed)) {
    send_not_fd_capable.add();
    last_problem_id.store(frame.id, std::memory_order_relaxed);
    wake_io_thread();
    return SendStatus::not_fd_capable;
  }
  outgoing.size = static_cast<std::uint8_t>(size);
  if (link_state.load(std::memory_order_acquire) != LinkState::up) {
    send_dropped_link_down.add();
    wake_io_thread();
    return SendStatus::dropped_link_down;
  }
  // Frames already waiting go first: only an empty retry queue lets this one overtake nothing.
  if (send_queue.write_available() != options.send_queue_capacity) return enqueue(outgoing);

  for (int attempt = 0; attempt < 2; ++attempt) {
    if (::send(can_fd, &outgoing.kernel, size, MSG_DONTWAIT) == static_cast<ssize_t>(size)) {
      frames_sent.add();
      return SendStatus::sent;
    }
    const int error = errno;
    if (error == EAGAIN || error == EWOULDBLOCK) {
      send_would_block.add();
      return enqueue(outgoing);
    }
    if (error == ENOBUFS) {
      send_no_buffer.add();
      return enqueue(outgoing);
    }
    if (link_gone_error(error)) {
      // The first answer may be a socket error left pending by an earlier link change; a second
      // write tells whether the link is really gone.
      if (attempt == 0) continue;
      send_dropped_link_down.add();
      link_check_requested.store(true, std::memory_order_relaxed);
      wake_io_thread();
      return SendStatus::dropped_link_down;
    }
    if (error == EINVAL && frame.fd) {  // the interface MTU became classic under us
      send_not_fd_capable.add();
      last_problem_id.store(frame.id, std::memory_order_relaxed);
      link_check_requested.store(true, std::memory_order_relaxed);
      wake_io_thread();
      return SendStatus::not_fd_capable;
    }
    send_rejected.add();
    last_problem_id.store(frame.id, std::memory_order_relaxed);
    last_send_errno.store(error, std::memory_order_relaxed);
    wake_io_thread();
    return SendStatus::rejected;
  }
  return SendStatus::rejected;  // not reached
}

SendStatus SocketCanBus::Impl::enqueue(const OutgoingFrame& outgoing) noexcept {
  if (!send_queue.push(outgoing)) {
    send_queue_overflows.add();
    wake_io_thread();
    return SendStatus::dropped_queue_full;
  }
  const std::uint64_t waiting = options.send_queue_capacity - send_queue.write_available();
  if (waiting > send_queue_high_water.load(std::memory_order_relaxed)) {
    send_queue_high_water.store(waiting, std::memory_order_relaxed);
  }
  wake_io_thread();
  return SendStatus::queued;
}

void SocketCanBus::Impl::wake_io_thread() noexcept {
  // One eventfd write per wake-up; the I/O thread clears the flag before it looks at the queues.
  if (!wakeup_pending.exchange(true, std::memory_order_acq_rel)) {
    const std::uint64_t one = 1;
    [[maybe_unused]] const ssize_t written = ::write(wakeup_fd, &one, sizeof one);
  }
}

// ------------------------------------------------------------------------------------------------
// I/O thread: receiving

void SocketCanBus::Impl::wait_readable() {
  can_descriptor.async_wait(stream_descriptor::wait_read,
                            [self = shared_from_this()](const boost::system::error_code& error) {
                              if (error || self->closed) return;
                              self->on_readable();
                            });
}

void SocketCanBus::Impl::on_readable() {
  const std::uint64_t overflows_before = receive_queue_overflows.load();
  const std::uint64_t drops_before = kernel_receive_drops.load();
  for (int round = 0; round < receive_rounds_per_wakeup; ++round) {
    for (mmsghdr& message : messages) {
      message.msg_hdr.msg_controllen = sizeof(ControlBuffer::bytes);
      message.msg_hdr.msg_flags = 0;
    }
    const int count =
        ::recvmmsg(can_fd, messages.data(), static_cast<unsigned>(messages.size()), MSG_DONTWAIT, nullptr);
    if (count < 0) {
      const int error = errno;
      if (error == EINTR) continue;
      if (error == EAGAIN || error == EWOULDBLOCK) break;
      if (link_gone_error(error)) {  // the kernel reports the link change once; more frames may follow
        check_link_now();
        continue;
      }
      logger->error("{}: receiving failed: {}", options.interface, std::strerror(error));
      break;
    }
    receive_batches.add();
    const nanoseconds offset = realtime_minus_monotonic();
    for (int index = 0; index < count; ++index) {
      handle_message(frames[static_cast<std::size_t>(index)], messages[static_cast<std::size_t>(index)].msg_len,
                     messages[static_cast<std::size_t>(index)].msg_hdr, offset);
    }
    if (static_cast<std::size_t>(count) < messages.size()) break;
  }
  if (const std::uint64_t dropped = receive_queue_overflows.load() - overflows_before; dropped > 0) {
    emit(make_event(BusEventKind::receive_queue_overflow, dropped));
  }
  if (const std::uint64_t dropped = kernel_receive_drops.load() - drops_before; dropped > 0) {
    emit(make_event(BusEventKind::kernel_receive_drops, dropped));
  }
  wait_readable();
}

void SocketCanBus::Impl::handle_message(const canfd_frame& kernel, std::size_t size, msghdr& header,
                                        nanoseconds realtime_minus_monotonic) {
  const DecodedKernelFrame decoded = decode_kernel_frame(kernel, size);
  can::TimedFrame received;
  received.timestamp_source = can::TimestampSource::user_space;
  for (cmsghdr* control = CMSG_FIRSTHDR(&header); control != nullptr; control = CMSG_NXTHDR(&header, control)) {
    if (control->cmsg_level != SOL_SOCKET) continue;
    if (control->cmsg_type == SCM_TIMESTAMPING && control->cmsg_len >= CMSG_LEN(sizeof(scm_timestamping))) {
      scm_timestamping stamps;
      std::memcpy(&stamps, CMSG_DATA(control), sizeof stamps);
      const nanoseconds software = to_nanoseconds(stamps.ts[0]);
      if (software.count() != 0) {
        received.time = software;
        received.timestamp_source = can::TimestampSource::kernel;
      }
      received.hardware_time = to_nanoseconds(stamps.ts[2]);
    } else if (control->cmsg_type == SO_RXQ_OVFL && control->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t))) {
      std::uint32_t cumulative = 0;
      std::memcpy(&cumulative, CMSG_DATA(control), sizeof cumulative);
      note_kernel_drops(cumulative);
    }
  }
  if (!decoded.valid) return;  // neither classic nor FD (CAN XL is not enabled on this socket)
  if (received.timestamp_source == can::TimestampSource::user_space) {
    received.time = clock_now(CLOCK_REALTIME);
  }
  received.monotonic_time = received.time - realtime_minus_monotonic;

  if (decoded.error_frame) {
    error_frames_received.add();
    BusEvent event;
    event.kind = BusEventKind::error_frame;
    event.monotonic_time = received.monotonic_time;
    event.error = decode_error_frame(kernel.can_id, std::span<const std::uint8_t>(kernel.data, decoded.frame.length));
    emit(event);
    return;
  }
  received.frame = decoded.frame;
  received.error_state_indicator = decoded.error_state_indicator;
  received.origin = (header.msg_flags & MSG_CONFIRM)     ? can::FrameOrigin::own
                    : (header.msg_flags & MSG_DONTROUTE) ? can::FrameOrigin::local
                                                         : can::FrameOrigin::bus;
  if (receive_queue.push(received)) {
    frames_received.add();
  } else {
    receive_queue_overflows.add();
  }
}

void SocketCanBus::Impl::note_kernel_drops(std::uint32_t cumulative) {
  // The kernel's count wraps at 2^32; the difference in unsigned arithmetic survives that.
  const std::uint32_t new_drops = cumulative - last_kernel_drop_count;
  if (new_drops == 0 || new_drops > 0x80000000U) return;  // nothing new, or an older value
  last_kernel_drop_count = cumulative;
  kernel_receive_drops.add(new_drops);
}

// ------------------------------------------------------------------------------------------------
// I/O thread: the link

void SocketCanBus::Impl::wait_link_messages() {
  if (netlink_fd < 0) return;
  netlink_descriptor.async_wait(stream_descriptor::wait_read,
                                [self = shared_from_this()](const boost::system::error_code& error) {
                                  if (error || self->closed) return;
                                  self->on_link_messages();
                                });
}

void SocketCanBus::Impl::on_link_messages() {
  while (true) {
    const ssize_t length = ::recv(netlink_fd, netlink_buffer.data(), netlink_buffer.size(), MSG_DONTWAIT);
    if (length < 0) {
      const int error = errno;
      if (error == EINTR) continue;
      if (error == EAGAIN || error == EWOULDBLOCK) break;
      if (error == ENOBUFS) {  // notifications were lost: ask the kernel directly
        check_link_now();
        continue;
      }
      logger->warn("{}: rtnetlink: {}; relying on the periodic check", options.interface, std::strerror(error));
      return;
    }
    if (length == 0) break;
    const bool well_formed =
        parse_link_messages(std::span<const std::uint8_t>(netlink_buffer.data(), static_cast<std::size_t>(length)),
                            [this](const LinkMessage& message) { on_link_message(message); });
    if (!well_formed) check_link_now();
  }
  flush_send_queue();
  report_counters();
  wait_link_messages();
}

void SocketCanBus::Impl::on_link_message(const LinkMessage& message) {
  if (message.removed) {
    if (message.index == bound_index) {
      bound_index = 0;
      set_link_state(LinkState::absent);
    }
    return;
  }
  if (message.name != options.interface) return;
  update_link(message.index, message.flags, message.mtu, message.type);
}

void SocketCanBus::Impl::check_link_now() {
  const LinkSnapshot link = query_link(can_fd, options.interface);
  if (!link.exists) {
    if (bound_index != 0) {
      bound_index = 0;
      set_link_state(LinkState::absent);
    }
    return;
  }
  update_link(link.index, link.flags, link.mtu, link.type);
}

void SocketCanBus::Impl::update_link(int index, std::uint32_t flags, std::uint32_t mtu, std::uint16_t type) {
  if (type != arphrd_can) {
    if (!wrong_type_reported) {
      logger->error("{}: the interface of that name is not a CAN interface (link type {}); not attaching",
                    options.interface, type);
      wrong_type_reported = true;
    }
    return;
  }
  wrong_type_reported = false;
  if (index != bound_index) {
    if (!attach(index)) {
      logger->error("{}: cannot bind to the interface (index {}): {}", options.interface, index, std::strerror(errno));
      return;
    }
    if (attached_once) reattachments.add();
    attached_once = true;
    BusEvent event = make_event(BusEventKind::link_attached);
    event.interface_index = index;
    emit(event);
  }
  if (mtu != 0) interface_fd_capable.store(options.fd && mtu == CANFD_MTU, std::memory_order_relaxed);
  set_link_state(link_is_running(flags) ? LinkState::up : LinkState::down);
}

bool SocketCanBus::Impl::attach(int index) {
  // The kernel forgets a socket's filters when its interface is unregistered, so they are set
  // again on every bind. Never throws: it also runs on the I/O thread when an interface returns.
  const void* filters = options.receive ? kernel_filters.data() : nullptr;
  const auto filters_size =
      options.receive ? static_cast<socklen_t>(kernel_filters.size() * sizeof(can_filter)) : socklen_t{0};
  if (::setsockopt(can_fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters, filters_size) != 0) return false;
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = index;
  if (::bind(can_fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) return false;
  bound_index = index;
  return true;
}

void SocketCanBus::Impl::set_link_state(LinkState state) {
  const LinkState previous = link_state.exchange(state, std::memory_order_acq_rel);
  if (previous == state) return;
  switch (state) {
    case LinkState::up:
      report_counters();  // the drops of the time it was down belong to that time's totals
      emit(make_event(BusEventKind::link_up));
      break;
    case LinkState::down:
      link_down_events.add();
      emit(make_event(BusEventKind::link_down));
      drop_send_queue();
      break;
    case LinkState::absent:
      link_removed_events.add();
      emit(make_event(BusEventKind::link_removed));
      drop_send_queue();
      break;
  }
}

// ------------------------------------------------------------------------------------------------
// I/O thread: sending what the kernel pushed back

void SocketCanBus::Impl::wait_wakeup() {
  wakeup_descriptor.async_wait(stream_descriptor::wait_read,
                               [self = shared_from_this()](const boost::system::error_code& error) {
                                 if (error || self->closed) return;
                                 std::uint64_t value = 0;
                                 [[maybe_unused]] const ssize_t read = ::read(self->wakeup_fd, &value, sizeof value);
                                 self->wakeup_pending.exchange(false, std::memory_order_acq_rel);
                                 if (self->link_check_requested.exchange(false, std::memory_order_relaxed)) {
                                   self->check_link_now();
                                 }
                                 self->flush_send_queue();
                                 self->report_counters();
                                 self->wait_wakeup();
                               });
}

void SocketCanBus::Impl::flush_send_queue() {
  if (waiting_writable || retry_timer_armed || closed) return;  // a completion will call again
  while (send_queue.read_available() > 0) {
    if (link_state.load(std::memory_order_acquire) != LinkState::up) {
      drop_send_queue();
      return;
    }
    OutgoingFrame& outgoing = send_queue.front();
    if (::send(can_fd, &outgoing.kernel, outgoing.size, MSG_DONTWAIT) == static_cast<ssize_t>(outgoing.size)) {
      send_queue.pop();
      frames_sent.add();
      frames_sent_after_retry.add();
      continue;
    }
    const int error = errno;
    if (error == EAGAIN || error == EWOULDBLOCK) {
      // The socket send buffer is full: it signals writable when the kernel has freed room.
      send_would_block.add();
      waiting_writable = true;
      can_descriptor.async_wait(stream_descriptor::wait_write,
                                [self = shared_from_this()](const boost::system::error_code& wait_error) {
                                  self->waiting_writable = false;
                                  if (wait_error || self->closed) return;
                                  self->flush_send_queue();
                                  self->report_counters();
                                });
      return;
    }
    if (error == ENOBUFS || link_gone_error(error)) {
      // ENOBUFS: the device queue is full but the socket stays writable, so poll on a timer.
      // A link error: the link state decides on the next round (or the queue is dropped).
      if (error == ENOBUFS) {
        send_no_buffer.add();
      } else {
        check_link_now();
      }
      retry_timer_armed = true;
      retry_timer.expires_after(options.retry_interval);
      retry_timer.async_wait([self = shared_from_this()](const boost::system::error_code& wait_error) {
        self->retry_timer_armed = false;
        if (wait_error || self->closed) return;
        self->flush_send_queue();
        self->report_counters();
      });
      return;
    }
    last_problem_id.store(outgoing.kernel.can_id & CAN_EFF_MASK, std::memory_order_relaxed);
    last_send_errno.store(error, std::memory_order_relaxed);
    send_queue.pop();
    send_rejected.add();
  }
}

void SocketCanBus::Impl::drop_send_queue() {
  const std::size_t dropped = send_queue.consume_all([](const OutgoingFrame&) {});
  if (dropped > 0) send_dropped_link_down.add(dropped);
}

// ------------------------------------------------------------------------------------------------
// I/O thread: housekeeping and events

void SocketCanBus::Impl::schedule_check() {
  check_timer.expires_after(options.link_check_interval);
  check_timer.async_wait([self = shared_from_this()](const boost::system::error_code& error) {
    if (error || self->closed) return;
    self->check_link_now();
    std::uint32_t memory[SK_MEMINFO_VARS] = {};
    socklen_t length = sizeof memory;
    if (::getsockopt(self->can_fd, SOL_SOCKET, SO_MEMINFO, memory, &length) == 0 &&
        length >= (SK_MEMINFO_DROPS + 1) * sizeof(std::uint32_t)) {
      const std::uint64_t before = self->kernel_receive_drops.load();
      self->note_kernel_drops(memory[SK_MEMINFO_DROPS]);
      if (const std::uint64_t dropped = self->kernel_receive_drops.load() - before; dropped > 0) {
        self->emit(make_event(BusEventKind::kernel_receive_drops, dropped));
      }
    }
    self->flush_send_queue();
    self->report_counters();
    self->log_lines(self->event_log->check(clock_now(CLOCK_MONOTONIC)));
    self->schedule_check();
  });
}

void SocketCanBus::Impl::report_counters() {
  auto report = [&](const Counter& counter, std::uint64_t& reported_value, BusEventKind kind) {
    const std::uint64_t value = counter.load();
    if (value == reported_value) return;
    BusEvent event = make_event(kind, value - reported_value);
    event.frame_id = last_problem_id.load(std::memory_order_relaxed);
    event.error_number = last_send_errno.load(std::memory_order_relaxed);
    reported_value = value;
    emit(event);
  };
  report(send_queue_overflows, reported.send_queue_overflows, BusEventKind::send_queue_overflow);
  report(send_dropped_link_down, reported.send_dropped_link_down, BusEventKind::send_dropped_link_down);
  report(send_rejected, reported.send_rejected, BusEventKind::send_rejected);
  report(send_invalid, reported.send_invalid, BusEventKind::invalid_frames);
  report(send_not_fd_capable, reported.send_not_fd_capable, BusEventKind::fd_frame_on_classic_bus);
}

void SocketCanBus::Impl::emit(BusEvent event) {
  log_lines(event_log->record(event));
  if (!event_queue.push(event)) events_dropped.add();
  if (options.event_handler) {
    try {
      options.event_handler(event);
    } catch (const std::exception& error) {
      logger->error("{}: the event handler threw: {}", options.interface, error.what());
    } catch (...) {
      logger->error("{}: the event handler threw", options.interface);
    }
  }
}

void SocketCanBus::Impl::log_lines(const std::vector<BusLogLine>& lines) {
  for (const BusLogLine& line : lines) logger->log(line.level, "{}", line.text);
  warnings_suppressed.add(event_log->suppressed() - warnings_suppressed.load());
}

// ------------------------------------------------------------------------------------------------

SocketCanBus::SocketCanBus(boost::asio::io_context& io, BusOptions options)
    : impl_(std::make_shared<Impl>(io, std::move(options))) {
  impl_->start();
}

SocketCanBus::~SocketCanBus() { impl_->close(); }

SendStatus SocketCanBus::send(const Frame& frame, bool error_frame) noexcept { return impl_->send(frame, error_frame); }

bool SocketCanBus::try_receive(can::TimedFrame& frame) noexcept { return impl_->receive_queue.pop(frame); }

std::size_t SocketCanBus::receive(std::span<can::TimedFrame> frames) noexcept {
  return impl_->receive_queue.pop(frames.data(), frames.size());
}

bool SocketCanBus::try_pop_event(BusEvent& event) noexcept { return impl_->event_queue.pop(event); }

BusStatistics SocketCanBus::statistics() const noexcept {
  const Impl& impl = *impl_;
  BusStatistics statistics;
  statistics.frames_received = impl.frames_received.load();
  statistics.error_frames_received = impl.error_frames_received.load();
  statistics.kernel_receive_drops = impl.kernel_receive_drops.load();
  statistics.receive_queue_overflows = impl.receive_queue_overflows.load();
  statistics.receive_batches = impl.receive_batches.load();
  statistics.frames_sent = impl.frames_sent.load();
  statistics.frames_sent_after_retry = impl.frames_sent_after_retry.load();
  statistics.send_no_buffer = impl.send_no_buffer.load();
  statistics.send_would_block = impl.send_would_block.load();
  statistics.send_queue_overflows = impl.send_queue_overflows.load();
  statistics.send_dropped_link_down = impl.send_dropped_link_down.load();
  statistics.send_rejected = impl.send_rejected.load();
  statistics.send_invalid = impl.send_invalid.load();
  statistics.send_not_fd_capable = impl.send_not_fd_capable.load();
  statistics.send_queue_high_water = impl.send_queue_high_water.load(std::memory_order_relaxed);
  statistics.link_down_events = impl.link_down_events.load();
  statistics.link_removed_events = impl.link_removed_events.load();
  statistics.reattachments = impl.reattachments.load();
  statistics.events_dropped = impl.events_dropped.load();
  statistics.warnings_suppressed = impl.warnings_suppressed.load();
  statistics.link_state = impl.link_state.load(std::memory_order_acquire);
  return statistics;
}

LinkState SocketCanBus::link_state() const noexcept { return impl_->link_state.load(std::memory_order_acquire); }

bool SocketCanBus::fd_capable() const noexcept { return impl_->interface_fd_capable.load(std::memory_order_relaxed); }

const std::string& SocketCanBus::interface_name() const noexcept { return impl_->options.interface; }

}  // namespace hilemu::can_io
