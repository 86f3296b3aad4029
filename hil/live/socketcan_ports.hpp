#pragma once
// The buses of a live run on SocketCAN: one can_io::SocketCanBus per bus of the mapping, all on one
// I/O thread (Boost.Asio), each seen by the LiveRunner as a BusPort. Built by the caller from the
// mapping's buses and the command line (`--iface NAME=IFACE`), so the runner itself never opens a
// socket and tests run the same runner on in-process ports.

#include <memory>
#include <span>
#include <thread>
#include <vector>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include "can_io/socketcan_bus.hpp"
#include "hil/live/live_runner.hpp"

namespace hilemu::hil {

class SocketCanPorts {
 public:
  // Opens every bus (throws can_io::TransportError naming the interface) and starts the I/O thread.
  // `receive_capacity`: each bus's receive queue holds at least this many frames.
  SocketCanPorts(std::vector<can_io::BusOptions> buses, std::size_t receive_capacity);
  ~SocketCanPorts();  // stops the I/O thread and closes the buses
  SocketCanPorts(const SocketCanPorts&) = delete;
  SocketCanPorts& operator=(const SocketCanPorts&) = delete;

  std::span<BusPort* const> ports() const noexcept { return ports_; }
  // Fills each BusResult's SocketCAN statistics (link, kernel drops, retries).
  void add_statistics(LiveResult& result) const;

 private:
  class Port;

  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_;
  std::vector<std::unique_ptr<can_io::SocketCanBus>> buses_;
  std::vector<std::unique_ptr<Port>> owned_ports_;
  std::vector<BusPort*> ports_;
  std::thread io_thread_;
};

}  // namespace hilemu::hil
