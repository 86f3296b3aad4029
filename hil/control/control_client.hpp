#pragma once
// The client side of the control API for `hilemu ctl` (tools/hilemu_ctl.py is the Python one):
// the request line built from a command and key=value arguments, sent over the Unix socket, and
// the one answer line read back.

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace hilemu::hil::control {

// `COMMAND key=value ...` as one JSON request line: each value is read as JSON when it is JSON
// (numbers, true/false, null, [lists], {objects}), else as a string; a dotted key (options.speed=80)
// makes nested objects. A single argument starting with '{' is taken as the whole request.
// Throws UsageError.
std::string request_line(const std::string& command, const std::vector<std::string>& arguments);

// Sends `line` to the endpoint at `socket` and returns its answer line (without the newline).
// Throws ControlError when it cannot connect or no answer comes within `timeout`.
std::string call(const std::filesystem::path& socket, const std::string& line, std::chrono::milliseconds timeout);

}  // namespace hilemu::hil::control
