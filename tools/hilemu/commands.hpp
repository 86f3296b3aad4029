#pragma once
// The subcommands of the `hilemu` program, one file each (cantools style: `hilemu dbc decode ...`).
// Each adds itself to the parent CLI11 app and returns nothing; its callback sets the exit status
// through `CommandResult`.

#include <CLI/CLI.hpp>

namespace hilemu::hil {

// Exit status of the subcommand that ran; 0 unless a callback set it.
int& command_exit_status();

// For an option whose value names a file, a socket or a scenario: an empty value (`--control "$SOCK"`
// with SOCK unset) is a usage error, not "the option left out".
inline const CLI::Validator not_empty(
    [](const std::string& value) {
      return value.empty() ? std::string("an empty value (an unset shell variable?)") : std::string();
    },
    "", "not empty");

void add_dbc_command(CLI::App& app);        // hilemu dbc info|decode|encode
void add_scenario_command(CLI::App& app);   // hilemu scenario NAME --vehicle PRESET --out run.csv
void add_linearize_command(CLI::App& app);  // hilemu linearize --vehicle PRESET --speed V
void add_run_command(CLI::App& app);        // hilemu run --iface vcan0
void add_replay_command(CLI::App& app);     // hilemu replay DIR --check
void add_log_command(CLI::App& app);        // hilemu log convert IN OUT | hilemu log info FILE
void add_ctl_command(CLI::App& app);        // hilemu ctl --socket PATH status
void add_sweep_command(CLI::App& app);      // hilemu sweep plan|case|run|report FILE

}  // namespace hilemu::hil
