// Entry point of the `hilemu` program: parses the command line and hands over to a subcommand.

#include <CLI/CLI.hpp>

#include "tools/hilemu/commands.hpp"

namespace hilemu::hil {
int& command_exit_status() {
  static int status = 0;
  return status;
}
}  // namespace hilemu::hil

int main(int argc, char** argv) {
  CLI::App app{"hilemu - hardware-in-the-loop CAN bus vehicle emulator"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string{HILEMU_VERSION});
  hilemu::hil::add_dbc_command(app);
  hilemu::hil::add_scenario_command(app);
  hilemu::hil::add_linearize_command(app);
  hilemu::hil::add_run_command(app);
  hilemu::hil::add_replay_command(app);
  CLI11_PARSE(app, argc, argv);
  return hilemu::hil::command_exit_status();
}
