#pragma once
// `hilemu run --control PATH [--control-tcp HOST:PORT]`: the live control API's endpoint
// (docs/control.md). A Unix-domain stream socket (created 0600: only the user who runs hilemu may
// connect; a stale socket left by a killed run is replaced, any other file at PATH refused), and
// optionally a TCP listener, refused on a non-loopback address unless allow_remote. It runs
// Boost.Asio on its own thread: reads JSON lines, parses and validates them (command.hpp), hands
// the valid ones to the loop through the CommandChannel and writes each answer back to the
// connection that asked.
//
// What a client cannot do to the run: a line longer than max_line_bytes gets one error answer and
// everything up to its next newline is discarded (the connection resynchronises there; 1 MB of
// garbage costs one answer); more than `capacity` commands in flight get "busy" answers; more than
// max_connections clients get one error line and are closed; a client that does not read its
// answers is closed once max_pending_output bytes wait for it; a client that disconnects with a
// command in flight loses only its answer (the command still applies).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "common/error.hpp"
#include "hil/control/command_channel.hpp"

namespace hilemu::hil {
struct Setup;
}

namespace hilemu::hil::control {

// An endpoint that cannot be opened (a file in the way, a bad or non-loopback address): exit 2.
class ControlError : public Error {
 public:
  using Error::Error;
};

struct EndpointOptions {
  std::filesystem::path socket_path;  // "": no Unix socket
  std::string tcp;                    // "HOST:PORT"; "": no TCP
  bool allow_remote = false;          // TCP on a non-loopback address
  std::size_t max_connections = 16;
  std::size_t max_pending_output = 1 << 20;  // bytes of answers waiting for one client
};

struct EndpointStatistics {
  std::uint64_t connections = 0;
  std::uint64_t refused_connections = 0;
  std::uint64_t requests = 0;
  std::uint64_t bad_requests = 0;  // not JSON, unknown command, bad argument, line too long
  std::uint64_t busy = 0;          // refused because `capacity` commands were in flight
};

class ControlEndpoint {
 public:
  // Opens the socket(s) and starts the thread; throws ControlError. `setup` and `channel` must
  // outlive the endpoint.
  ControlEndpoint(EndpointOptions options, const Setup& setup, CommandChannel& channel);
  // Stops the thread (answers already given are written first, for up to 200 ms), closes every
  // connection, removes the socket file. Idempotent; the destructor calls it.
  void close();
  ~ControlEndpoint();
  ControlEndpoint(const ControlEndpoint&) = delete;
  ControlEndpoint& operator=(const ControlEndpoint&) = delete;

  // The TCP port listened on (a given port 0 picks one), if any.
  std::optional<std::uint16_t> tcp_port() const noexcept { return tcp_port_; }
  // Exact after close(); a snapshot while it runs.
  EndpointStatistics statistics() const;

  struct State;  // the implementation's (Boost.Asio stays out of this header)

 private:
  std::unique_ptr<State> state_;
  std::optional<std::uint16_t> tcp_port_;
  std::thread thread_;
};

}  // namespace hilemu::hil::control
