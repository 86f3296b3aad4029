#include "hil/control/control_client.hpp"

#include <cerrno>
#include <cstring>

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "common/error.hpp"
#include "hil/control/command.hpp"
#include "hil/control/control_endpoint.hpp"

namespace hilemu::hil::control {

std::string request_line(const std::string& command, const std::vector<std::string>& arguments) {
  using nlohmann::json;
  if (!command.empty() && command.front() == '{') {
    if (!arguments.empty()) throw UsageError("a raw JSON request takes no further arguments");
    try {
      return json::parse(command).dump();
    } catch (const json::parse_error& error) {
      throw UsageError(std::string("the request is not JSON: ") + error.what());
    }
  }
  json request = {{"id", 1}, {"command", command}};
  for (const std::string& argument : arguments) {
    const std::size_t equals = argument.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw UsageError("'" + argument + "' is not key=value (e.g. value=0.3, wheels=[\"FL\",\"RL\"], text=\"lap 2\")");
    }
    const std::string text = argument.substr(equals + 1);
    json value = json::parse(text, nullptr, false);
    if (value.is_discarded()) value = text;
    json* target = &request;
    std::string key = argument.substr(0, equals);
    for (std::size_t dot = key.find('.'); dot != std::string::npos; dot = key.find('.')) {
      target = &(*target)[key.substr(0, dot)];
      if (!target->is_object() && !target->is_null()) throw UsageError("'" + argument + "': a key is given twice");
      key.erase(0, dot + 1);
    }
    (*target)[key] = value;
  }
  return request.dump();
}

std::string call(const std::filesystem::path& socket_path, const std::string& line, std::chrono::milliseconds timeout) {
  const std::string where = socket_path.string();
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (where.size() >= sizeof address.sun_path) throw ControlError(where + ": the path is too long for a Unix socket");
  std::memcpy(address.sun_path, where.c_str(), where.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw ControlError(std::string("socket: ") + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    throw ControlError(where + ": cannot connect: " + std::strerror(errno) + " (is `hilemu run --control " + where +
                       "` running?)");
  }
  const std::string request = line + "\n";
  for (std::size_t sent = 0; sent < request.size();) {
    const ssize_t written = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (written < 0) {
      if (errno == EINTR) continue;
      throw ControlError(where + ": cannot send: " + std::strerror(errno));
    }
    sent += static_cast<std::size_t>(written);
  }
  std::string answer;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  char buffer[4096];
  for (;;) {
    const std::size_t newline = answer.find('\n');
    if (newline != std::string::npos) return answer.substr(0, newline);
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    pollfd wait{fd, POLLIN, 0};
    if (left.count() <= 0 || ::poll(&wait, 1, static_cast<int>(left.count())) == 0) {
      throw ControlError(where + ": no answer within " + std::to_string(timeout.count()) + " ms");
    }
    const ssize_t got = ::recv(fd, buffer, sizeof buffer, 0);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) throw ControlError(where + ": the endpoint closed the connection without an answer (the run ended?)");
    answer.append(buffer, static_cast<std::size_t>(got));
    if (answer.size() > max_line_bytes * 16) throw ControlError(where + ": the answer is too long");
  }
}

}  // namespace hilemu::hil::control
