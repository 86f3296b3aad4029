// hilemu replay: placeholder until the work that owns this subcommand lands.

#include <iostream>

#include "tools/hilemu/commands.hpp"

namespace hilemu::app {

void add_replay_command(CLI::App& app) {
  auto* command = app.add_subcommand("replay", "(not available yet in this build)");
  command->callback([] {
    std::cerr << "hilemu replay: not available yet in this build\n";
    command_exit_status() = 2;
  });
}

}  // namespace hilemu::app
