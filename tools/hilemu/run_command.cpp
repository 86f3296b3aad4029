// hilemu run: placeholder until the work that owns this subcommand lands.

#include <iostream>

#include "tools/hilemu/commands.hpp"

namespace hilemu::app {

void add_run_command(CLI::App& app) {
  auto* command = app.add_subcommand("run", "(not available yet in this build)");
  command->callback([] {
    std::cerr << "hilemu run: not available yet in this build\n";
    command_exit_status() = 2;
  });
}

}  // namespace hilemu::app
