// Entry point of the `hilemu` program: parses the command line, hands over to a subcommand, and is
// the one place that turns an error into a message and an exit status (common/error.hpp, README
// "Exit status").

#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/error.hpp"
#include "tools/hilemu/commands.hpp"

namespace hilemu::hil {
int& command_exit_status() {
  static int status = 0;
  return status;
}
}  // namespace hilemu::hil

namespace {

// "hilemu dbc decode": the program and the subcommands that were given, for error messages.
std::string command_name(const CLI::App& app) {
  std::string name = "hilemu";
  const CLI::App* current = &app;
  while (true) {
    const std::vector<CLI::App*> chosen = current->get_subcommands();
    if (chosen.empty()) return name;
    current = chosen.front();
    name += " " + current->get_name();
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hilemu - hardware-in-the-loop CAN bus vehicle emulator"};
  try {
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string{HILEMU_VERSION});
    hilemu::hil::add_dbc_command(app);
    hilemu::hil::add_scenario_command(app);
    hilemu::hil::add_linearize_command(app);
    hilemu::hil::add_run_command(app);
    hilemu::hil::add_replay_command(app);
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    // CLI11 prints its own message (and the help or version, which are not errors).
    const int status = app.exit(error);
    return status == 0 ? 0 : hilemu::exit_code(hilemu::ExitStatus::usage_or_input_error);
  } catch (...) {
    return hilemu::report_error(std::current_exception(), command_name(app), std::cerr);
  }
  return hilemu::hil::command_exit_status();
}
