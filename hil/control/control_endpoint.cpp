#include "hil/control/control_endpoint.hpp"

#include <cerrno>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>

#include <sys/stat.h>
#include <unistd.h>

#include <boost/asio.hpp>
#include <fmt/format.h>

namespace hilemu::hil::control {
namespace {

namespace asio = boost::asio;
using local_stream = asio::local::stream_protocol;

constexpr std::size_t read_chunk_bytes = 4096;

// The address of --control-tcp, refused when it is not a loopback one (unless allowed).
asio::ip::tcp::endpoint tcp_endpoint(const std::string& text, bool allow_remote) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    throw ControlError("--control-tcp: '" + text + "' is not HOST:PORT (e.g. 127.0.0.1:7878)");
  }
  std::string host = text.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  if (host == "localhost") host = "127.0.0.1";
  boost::system::error_code error;
  const asio::ip::address address = asio::ip::make_address(host, error);
  if (error) throw ControlError("--control-tcp: '" + host + "' is not an IP address (or localhost)");
  unsigned long port = 0;
  try {
    std::size_t used = 0;
    port = std::stoul(text.substr(colon + 1), &used);
    if (used != text.size() - colon - 1) throw std::invalid_argument("port");
  } catch (const std::exception&) {
    port = 65536;
  }
  if (port > 65535) throw ControlError("--control-tcp: '" + text.substr(colon + 1) + "' is not a port (0..65535)");
  if (!address.is_loopback() && !allow_remote) {
    throw ControlError("--control-tcp: " + host +
                       " is not a loopback address: anyone who reaches it could stop the run or change the road; "
                       "give --control-allow-remote to listen there anyway (docs/control.md, Security)");
  }
  return {address, static_cast<std::uint16_t>(port)};
}

}  // namespace

class Connection {
 public:
  virtual ~Connection() = default;
  virtual void send(std::string line) = 0;
  virtual void close_after_writes() = 0;
};

struct ControlEndpoint::State {
  EndpointOptions options;
  const Setup& setup;
  CommandChannel& channel;
  asio::io_context io;
  std::optional<local_stream::acceptor> local_acceptor;
  std::optional<asio::ip::tcp::acceptor> tcp_acceptor;
  asio::posix::stream_descriptor wakeup;
  std::map<std::uint64_t, std::weak_ptr<Connection>> connections;
  std::uint64_t next_connection = 1;
  bool closing = false;
  ino_t socket_inode = 0;
  dev_t socket_device = 0;
  mutable std::mutex statistics_mutex;
  EndpointStatistics statistics;

  State(EndpointOptions given, const Setup& run_setup, CommandChannel& command_channel)
      : options(std::move(given)), setup(run_setup), channel(command_channel), wakeup(io) {}

  void count(std::uint64_t EndpointStatistics::*field) {
    std::lock_guard lock(statistics_mutex);
    ++(statistics.*field);
  }

  void handle_line(std::string_view line, std::uint64_t connection, Connection& to);
  void deliver_answers();
  void wait_for_answers();
  template <typename Acceptor>
  void accept(Acceptor& acceptor);
};

template <typename Socket>
class StreamConnection final : public Connection, public std::enable_shared_from_this<StreamConnection<Socket>> {
 public:
  StreamConnection(Socket socket, ControlEndpoint::State& state, std::uint64_t id)
      : socket_(std::move(socket)), state_(state), id_(id) {}

  void start() { read(); }

  void send(std::string line) override {
    if (!socket_.is_open()) return;
    line += '\n';
    pending_bytes_ += line.size();
    if (pending_bytes_ > state_.options.max_pending_output) {
      // The client does not read its answers: it is cut off rather than let its answers grow.
      close();
      return;
    }
    outgoing_.push_back(std::move(line));
    if (outgoing_.size() == 1) write();
  }

  void close_after_writes() override {
    closing_ = true;
    if (outgoing_.empty()) close();
  }

 private:
  void read() {
    auto self = this->shared_from_this();
    socket_.async_read_some(asio::buffer(buffer_), [this, self](const boost::system::error_code& error, std::size_t n) {
      if (error) {
        close();
        return;
      }
      consume(std::string_view(buffer_.data(), n));
      if (socket_.is_open() && !closing_) read();
    });
  }

  void consume(std::string_view data) {
    while (!data.empty()) {
      const std::size_t newline = data.find('\n');
      const std::string_view part = data.substr(0, newline);
      if (discarding_) {
        if (newline == std::string_view::npos) return;
        discarding_ = false;
      } else {
        if (line_.size() + part.size() > max_line_bytes) {
          state_.count(&EndpointStatistics::bad_requests);
          send(format_error(
              "null", fmt::format("line longer than {} bytes: discarded up to the next newline", max_line_bytes)));
          line_.clear();
          discarding_ = newline == std::string_view::npos;
        } else {
          line_.append(part);
          if (newline != std::string_view::npos) {
            if (!line_.empty() && line_.back() == '\r') line_.pop_back();
            if (line_.find_first_not_of(" \t") != std::string::npos) state_.handle_line(line_, id_, *this);
            line_.clear();
          }
        }
      }
      if (newline == std::string_view::npos) return;
      data.remove_prefix(newline + 1);
    }
  }

  void write() {
    auto self = this->shared_from_this();
    asio::async_write(socket_, asio::buffer(outgoing_.front()),
                      [this, self](const boost::system::error_code& error, std::size_t) {
                        // Empty: the connection was closed (its answers dropped) after this write
                        // had completed but before its handler ran.
                        if (error || outgoing_.empty()) {
                          close();
                          return;
                        }
                        pending_bytes_ -= outgoing_.front().size();
                        outgoing_.pop_front();
                        if (!outgoing_.empty()) {
                          write();
                        } else if (closing_) {
                          close();
                        }
                      });
  }

  void close() {
    boost::system::error_code ignored;
    if (socket_.is_open()) {
      socket_.shutdown(asio::socket_base::shutdown_both, ignored);
      socket_.close(ignored);
    }
    outgoing_.clear();
    pending_bytes_ = 0;
    state_.connections.erase(id_);
    // Shutting down: the last connection's answers are written, nothing else to wait for.
    if (state_.closing && state_.connections.empty()) state_.io.stop();
  }

  Socket socket_;
  ControlEndpoint::State& state_;
  std::uint64_t id_;
  std::array<char, read_chunk_bytes> buffer_{};
  std::string line_;
  bool discarding_ = false;
  bool closing_ = false;
  std::deque<std::string> outgoing_;
  std::size_t pending_bytes_ = 0;
};

void ControlEndpoint::State::handle_line(std::string_view line, std::uint64_t connection, Connection& to) {
  count(&EndpointStatistics::requests);
  std::string id;
  std::unique_ptr<Command> command;
  try {
    command = parse_command(line, setup, id);
  } catch (const CommandError& error) {
    count(&EndpointStatistics::bad_requests);
    to.send(format_error(id, error.what()));
    return;
  } catch (const std::exception& error) {
    // Anything else (out of memory) is answered too: escaping, it would leave the connection open and
    // unread, its slot lost to other clients.
    count(&EndpointStatistics::bad_requests);
    to.send(format_error(id, fmt::format("the request could not be read: {}", error.what())));
    return;
  }
  command->connection = connection;
  if (!channel.submit(command)) {
    count(&EndpointStatistics::busy);
    to.send(format_error(
        id, fmt::format("busy: {} commands are waiting for the loop; send again later", channel.capacity())));
  }
}

void ControlEndpoint::State::deliver_answers() {
  channel.clear_wakeup();
  while (std::unique_ptr<Command> command = channel.take_answer()) {
    const auto found = connections.find(command->connection);
    if (found == connections.end()) continue;  // the client left: the command applied, its answer is dropped
    if (const auto connection = found->second.lock()) connection->send(format_answer(*command));
  }
}

void ControlEndpoint::State::wait_for_answers() {
  wakeup.async_wait(asio::posix::descriptor_base::wait_read, [this](const boost::system::error_code& error) {
    if (error) return;
    deliver_answers();
    if (!closing) wait_for_answers();
  });
}

template <typename Acceptor>
void ControlEndpoint::State::accept(Acceptor& acceptor) {
  acceptor.async_accept([this, &acceptor](const boost::system::error_code& error, auto socket) {
    if (error) return;  // closed
    if (connections.size() >= options.max_connections) {
      count(&EndpointStatistics::refused_connections);
      const std::string refusal =
          format_error("null", fmt::format("too many connections ({}); try again later", options.max_connections)) +
          "\n";
      boost::system::error_code ignored;
      socket.non_blocking(true, ignored);
      socket.write_some(asio::buffer(refusal), ignored);
      socket.close(ignored);
    } else {
      count(&EndpointStatistics::connections);
      const std::uint64_t id = next_connection++;
      auto connection = std::make_shared<StreamConnection<decltype(socket)>>(std::move(socket), *this, id);
      connections[id] = connection;
      connection->start();
    }
    if (!closing) accept(acceptor);
  });
}

ControlEndpoint::ControlEndpoint(EndpointOptions options, const Setup& setup, CommandChannel& channel)
    : state_(std::make_unique<State>(std::move(options), setup, channel)) {
  State& state = *state_;
  const std::filesystem::path& path = state.options.socket_path;
  if (!path.empty()) {
    if (path.native().size() >= sizeof(sockaddr_un::sun_path)) {
      throw ControlError(fmt::format("--control {}: the path is longer than {} bytes (a Unix socket's limit)",
                                     path.string(), sizeof(sockaddr_un::sun_path) - 1));
    }
    struct stat existing {};
    if (::lstat(path.c_str(), &existing) == 0) {
      if (!S_ISSOCK(existing.st_mode)) {
        throw ControlError("--control " + path.string() +
                           ": a file that is not a socket is in the way (never replaced: give another path)");
      }
      local_stream::socket probe(state.io);
      boost::system::error_code error;
      probe.connect(local_stream::endpoint(path.string()), error);
      if (!error) {
        throw ControlError("--control " + path.string() + ": another program listens on this socket");
      }
      ::unlink(path.c_str());  // stale: left by a run that was killed
    }
    state.local_acceptor.emplace(state.io);
    boost::system::error_code error;
    state.local_acceptor->open(local_stream(), error);
    if (!error) {
      // Created 0600 from the start: no moment at which another user could connect.
      const mode_t previous = ::umask(0177);
      state.local_acceptor->bind(local_stream::endpoint(path.string()), error);
      ::umask(previous);
    }
    if (!error) state.local_acceptor->listen(asio::socket_base::max_listen_connections, error);
    if (error) throw ControlError("--control " + path.string() + ": cannot listen: " + error.message());
    struct stat created {};
    if (::stat(path.c_str(), &created) == 0) {
      state.socket_inode = created.st_ino;
      state.socket_device = created.st_dev;
    }
  }
  if (!state.options.tcp.empty()) {
    const asio::ip::tcp::endpoint endpoint = tcp_endpoint(state.options.tcp, state.options.allow_remote);
    state.tcp_acceptor.emplace(state.io);
    boost::system::error_code error;
    state.tcp_acceptor->open(endpoint.protocol(), error);
    if (!error) state.tcp_acceptor->set_option(asio::socket_base::reuse_address(true), error);
    if (!error) state.tcp_acceptor->bind(endpoint, error);
    if (!error) state.tcp_acceptor->listen(asio::socket_base::max_listen_connections, error);
    if (error) throw ControlError("--control-tcp " + state.options.tcp + ": cannot listen: " + error.message());
    tcp_port_ = state.tcp_acceptor->local_endpoint().port();
  }
  state.wakeup.assign(::dup(channel.wakeup_fd()));
  if (state.local_acceptor) state.accept(*state.local_acceptor);
  if (state.tcp_acceptor) state.accept(*state.tcp_acceptor);
  state.wait_for_answers();
  thread_ = std::thread([this] {
    // A handler that throws (out of memory formatting an answer) must not end the endpoint.
    for (;;) {
      try {
        state_->io.run();
        return;
      } catch (const std::exception&) {
        continue;
      }
    }
  });
}

ControlEndpoint::~ControlEndpoint() { close(); }

void ControlEndpoint::close() {
  if (!thread_.joinable()) return;
  State& state = *state_;
  asio::steady_timer deadline(state.io);
  asio::post(state.io, [&state, &deadline] {
    state.closing = true;
    boost::system::error_code ignored;
    if (state.local_acceptor) state.local_acceptor->close(ignored);
    if (state.tcp_acceptor) state.tcp_acceptor->close(ignored);
    state.deliver_answers();
    state.wakeup.close(ignored);
    const auto connections = state.connections;
    for (const auto& [id, weak] : connections) {
      if (const auto connection = weak.lock()) connection->close_after_writes();
    }
    if (state.connections.empty()) {
      state.io.stop();
      return;
    }
    deadline.expires_after(std::chrono::milliseconds(200));
    deadline.async_wait([&state](const boost::system::error_code&) { state.io.stop(); });
  });
  thread_.join();
  if (!state.options.socket_path.empty()) {
    struct stat current {};
    if (::lstat(state.options.socket_path.c_str(), &current) == 0 && current.st_ino == state.socket_inode &&
        current.st_dev == state.socket_device) {
      ::unlink(state.options.socket_path.c_str());
    }
  }
}

EndpointStatistics ControlEndpoint::statistics() const {
  std::lock_guard lock(state_->statistics_mutex);
  return state_->statistics;
}

}  // namespace hilemu::hil::control
