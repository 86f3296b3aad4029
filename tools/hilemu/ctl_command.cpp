// hilemu ctl: one command to a running `hilemu run --control PATH` (docs/control.md).
//
//   hilemu ctl --socket /tmp/hilemu.sock status
//   hilemu ctl --socket /tmp/hilemu.sock set_friction value=0.3 'wheels=["FL","RL"]'
//   hilemu ctl --socket /tmp/hilemu.sock scenario.start name=step_steer options.speed=80
//   hilemu ctl '{"command": "marker", "text": "lap 2"}'          (socket from $HILEMU_CONTROL)
//
// Prints the answer line; exit 0 when it says ok, 2 when it is an error or there is no answer.

#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/error.hpp"
#include "hil/control/control_client.hpp"
#include "tools/hilemu/commands.hpp"

namespace hilemu::hil {
namespace {

struct CtlArguments {
  std::string socket;
  double timeout_s = 5.0;
  std::string command;
  std::vector<std::string> arguments;
};

int ctl(const CtlArguments& arguments) {
  std::string socket = arguments.socket;
  if (socket.empty()) {
    const char* environment = std::getenv("HILEMU_CONTROL");
    if (environment == nullptr || *environment == '\0') {
      throw UsageError("give --socket PATH (the --control PATH of hilemu run) or set HILEMU_CONTROL");
    }
    socket = environment;
  }
  if (!(arguments.timeout_s > 0)) throw UsageError("--timeout must be positive");
  const std::string answer = control::call(socket, control::request_line(arguments.command, arguments.arguments),
                                           std::chrono::milliseconds(static_cast<long>(arguments.timeout_s * 1000)));
  std::cout << answer << '\n';
  const nlohmann::json parsed = nlohmann::json::parse(answer, nullptr, false);
  const bool ok = parsed.is_object() && parsed.value("ok", false);
  return exit_code(ok ? ExitStatus::success : ExitStatus::usage_or_input_error);
}

}  // namespace

void add_ctl_command(CLI::App& app) {
  auto arguments = std::make_shared<CtlArguments>();
  auto* command = app.add_subcommand("ctl",
                                     "send one command to a running `hilemu run --control PATH` "
                                     "(docs/control.md)");
  command->add_option("--socket", arguments->socket, "the control socket (default: $HILEMU_CONTROL)");
  command->add_option("--timeout", arguments->timeout_s, "seconds to wait for the answer")->capture_default_str();
  command
      ->add_option("command", arguments->command,
                   "status, state, set_friction, set_wind, scenario.start, scenario.stop, scenario.reset, "
                   "fault.inject, fault.clear, marker, stop; or a whole JSON request")
      ->required();
  command->add_option("arguments", arguments->arguments, "key=value (a JSON value, else a string; a.b=value nests)");
  command->callback([arguments] { command_exit_status() = ctl(*arguments); });
}

}  // namespace hilemu::hil
