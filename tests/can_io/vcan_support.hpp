#pragma once
// Helpers for the tests that run on a real SocketCAN kernel (label `vcan`): the I/O thread, a raw
// CAN socket acting as another node, child processes (can-utils, python-can) and throwaway vcan
// interfaces. Timeouts are generous on purpose: under qemu's TCG the clock means nothing.

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include "can/frame.hpp"

namespace hilemu::can_io::testing {

inline constexpr std::chrono::seconds generous_timeout{20};
// For a child process to start: `import can` alone takes some 20 s under TCG on a loaded host.
inline constexpr std::chrono::seconds process_start_timeout{120};

// Polls `condition` every millisecond until it holds or `timeout` passes; returns the last result.
bool wait_until(const std::function<bool()>& condition, std::chrono::milliseconds timeout = generous_timeout);

// Runs a shell command; returns its exit status (127 when it could not run).
int shell(const std::string& command);

// The interface the plain interoperability tests use (HILEMU_TEST_VCAN, default vcan0).
std::string test_interface();

// Whether this process may create and change interfaces (CAP_NET_ADMIN).
bool can_administer_links();

// Runs an io_context on its own thread until destroyed: the application's I/O thread.
class IoThread {
 public:
  explicit IoThread(boost::asio::io_context& io);
  ~IoThread();
  IoThread(const IoThread&) = delete;
  IoThread& operator=(const IoThread&) = delete;

 private:
  boost::asio::io_context& io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_;
  std::thread thread_;
};

// A vcan interface of its own for tests that take links down, delete them or add qdiscs; removed
// again on destruction.
class ScratchInterface {
 public:
  explicit ScratchInterface(std::string name, unsigned mtu = 72);
  ~ScratchInterface();
  ScratchInterface(const ScratchInterface&) = delete;
  ScratchInterface& operator=(const ScratchInterface&) = delete;
  const std::string& name() const { return name_; }
  void create(unsigned mtu = 72);  // again, after a test deleted it

 private:
  std::string name_;
};

// Another node on the bus: a plain blocking SocketCAN raw socket (CAN FD enabled).
class RawPeer {
 public:
  explicit RawPeer(const std::string& interface, bool receive_own = false);
  ~RawPeer();
  RawPeer(const RawPeer&) = delete;
  RawPeer& operator=(const RawPeer&) = delete;

  void send(const Frame& frame);
  // Sends raw kernel bytes (an error frame is a classic frame with CAN_ERR_FLAG in the id).
  void send_raw(std::uint32_t can_id, const std::vector<std::uint8_t>& data);
  std::optional<Frame> receive(std::chrono::milliseconds timeout = generous_timeout);
  void set_error_mask(std::uint32_t mask);
  void set_receive_buffer(int bytes);

 private:
  int fd_ = -1;
};

// A child process with its stdout on a pipe, killed and reaped on destruction.
class ChildProcess {
 public:
  explicit ChildProcess(const std::vector<std::string>& arguments);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  std::optional<std::string> read_line(std::chrono::milliseconds timeout = generous_timeout);
  void terminate();
  int wait();  // exit status, or 128 + signal

 private:
  int pid_ = -1;
  int stdout_fd_ = -1;
  std::string buffered_;
  std::optional<int> status_;
};

Frame make_frame(std::uint32_t id, std::vector<std::uint8_t> payload, bool extended = false, bool fd = false,
                 bool bitrate_switch = false);

}  // namespace hilemu::can_io::testing
