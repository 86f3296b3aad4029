#include "tests/can_io/vcan_support.hpp"

#include <net/if.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include <fcntl.h>

#include <fmt/format.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <linux/capability.h>
#include <poll.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace hilemu::can_io::testing {
namespace {

[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error(fmt::format("{}: {}", what, std::strerror(errno)));
}

}  // namespace

bool wait_until(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return condition();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  if (status == -1 || !WIFEXITED(status)) return 127;
  return WEXITSTATUS(status);
}

std::string test_interface() {
  const char* name = std::getenv("HILEMU_TEST_VCAN");
  return name != nullptr && *name != '\0' ? name : "vcan0";
}

bool can_administer_links() {
  __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[2]{};
  if (::syscall(SYS_capget, &header, data) != 0) return ::geteuid() == 0;
  return (data[CAP_NET_ADMIN / 32].effective & (1U << (CAP_NET_ADMIN % 32))) != 0;
}

IoThread::IoThread(boost::asio::io_context& io)
    : io_(io), work_(boost::asio::make_work_guard(io)), thread_([this] { io_.run(); }) {}

IoThread::~IoThread() {
  work_.reset();
  io_.stop();
  thread_.join();
  io_.restart();
}

ScratchInterface::ScratchInterface(std::string name, unsigned mtu) : name_(std::move(name)) {
  shell(fmt::format("ip link del dev {} 2>/dev/null", name_));
  create(mtu);
}

void ScratchInterface::create(unsigned mtu) {
  if (shell(fmt::format("ip link add dev {0} type vcan && ip link set dev {0} mtu {1} && ip link set dev {0} up", name_,
                        mtu)) != 0) {
    throw std::runtime_error("cannot create the vcan interface " + name_);
  }
}

ScratchInterface::~ScratchInterface() { shell(fmt::format("ip link del dev {} 2>/dev/null", name_)); }

RawPeer::RawPeer(const std::string& interface, bool receive_own) {
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) fail("peer socket(PF_CAN)");
  const int enable = 1;
  const int own = receive_own ? 1 : 0;
  ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &enable, sizeof enable);
  ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own);
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(::if_nametoindex(interface.c_str()));
  if (address.can_ifindex == 0) fail("peer: no interface " + interface);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) fail("peer bind");
}

RawPeer::~RawPeer() { ::close(fd_); }

void RawPeer::send(const Frame& frame) {
  canfd_frame kernel{};
  kernel.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0U) | (frame.remote ? CAN_RTR_FLAG : 0U);
  kernel.len = frame.length;
  kernel.flags = frame.bitrate_switch ? CANFD_BRS : 0;
  std::memcpy(kernel.data, frame.data.data(), frame.length);
  const std::size_t size = frame.fd ? CANFD_MTU : CAN_MTU;
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (::write(fd_, &kernel, size) == static_cast<ssize_t>(size)) return;
    // A link change leaves its error pending on every socket; the next write returns it once.
    if (errno != ENETDOWN && errno != ENODEV) break;
  }
  fail("peer write");
}

void RawPeer::send_raw(std::uint32_t can_id, const std::vector<std::uint8_t>& data) {
  can_frame kernel{};
  kernel.can_id = can_id;
  kernel.len = static_cast<std::uint8_t>(data.size());
  std::memcpy(kernel.data, data.data(), data.size());
  if (::write(fd_, &kernel, CAN_MTU) != static_cast<ssize_t>(CAN_MTU)) fail("peer write (raw)");
}

void RawPeer::set_receive_buffer(int bytes) {
  if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &bytes, sizeof bytes) != 0) {
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes);
  }
}

void RawPeer::set_error_mask(std::uint32_t mask) {
  ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask);
}

std::optional<Frame> RawPeer::receive(std::chrono::milliseconds timeout) {
  pollfd wait{fd_, POLLIN, 0};
  if (::poll(&wait, 1, static_cast<int>(timeout.count())) <= 0) return std::nullopt;
  canfd_frame kernel{};
  const ssize_t size = ::read(fd_, &kernel, sizeof kernel);
  if (size != static_cast<ssize_t>(CAN_MTU) && size != static_cast<ssize_t>(CANFD_MTU)) return std::nullopt;
  Frame frame;
  frame.fd = size == static_cast<ssize_t>(CANFD_MTU);
  frame.extended = (kernel.can_id & CAN_EFF_FLAG) != 0;
  frame.remote = (kernel.can_id & CAN_RTR_FLAG) != 0;
  frame.id = kernel.can_id & (frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  frame.bitrate_switch = frame.fd && (kernel.flags & CANFD_BRS) != 0;
  frame.length = kernel.len;
  std::memcpy(frame.data.data(), kernel.data, frame.length);
  return frame;
}

ChildProcess::ChildProcess(const std::vector<std::string>& arguments) {
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) fail("pipe");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  std::vector<char*> argv;
  for (const std::string& argument : arguments) argv.push_back(const_cast<char*>(argument.c_str()));
  argv.push_back(nullptr);
  const int error = posix_spawnp(&pid_, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  stdout_fd_ = pipe_fds[0];
  if (error != 0) {
    errno = error;
    fail("cannot start " + arguments.front());
  }
}

ChildProcess::~ChildProcess() {
  terminate();
  ::close(stdout_fd_);
}

std::optional<std::string> ChildProcess::read_line(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    if (const auto end = buffered_.find('\n'); end != std::string::npos) {
      std::string line = buffered_.substr(0, end);
      buffered_.erase(0, end + 1);
      return line;
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return std::nullopt;
    pollfd wait{stdout_fd_, POLLIN, 0};
    if (::poll(&wait, 1, static_cast<int>(left.count())) <= 0) continue;
    char chunk[4096];
    const ssize_t size = ::read(stdout_fd_, chunk, sizeof chunk);
    if (size <= 0) {
      if (buffered_.empty()) return std::nullopt;
      std::string line;
      line.swap(buffered_);
      return line;
    }
    buffered_.append(chunk, static_cast<std::size_t>(size));
  }
}

void ChildProcess::terminate() {
  if (status_ || pid_ <= 0) return;
  ::kill(pid_, SIGTERM);
  wait();
}

int ChildProcess::wait() {
  if (status_) return *status_;
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return *status_;
}

Frame make_frame(std::uint32_t id, std::vector<std::uint8_t> payload, bool extended, bool fd, bool bitrate_switch) {
  Frame frame;
  frame.id = id;
  frame.extended = extended;
  frame.fd = fd;
  frame.bitrate_switch = bitrate_switch;
  frame.length = static_cast<std::uint8_t>(payload.size());
  std::copy(payload.begin(), payload.end(), frame.data.begin());
  return frame;
}

}  // namespace hilemu::can_io::testing
