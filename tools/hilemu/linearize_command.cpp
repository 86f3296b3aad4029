// hilemu linearize: placeholder until the work that owns this subcommand lands.

#include <iostream>

#include "tools/hilemu/commands.hpp"

namespace hilemu::app {

void add_linearize_command(CLI::App& app) {
  auto* command = app.add_subcommand("linearize", "(not available yet in this build)");
  command->callback([] {
    std::cerr << "hilemu linearize: not available yet in this build\n";
    command_exit_status() = 2;
  });
}

}  // namespace hilemu::app
