// Entry point of the `hilemu` program: parses the command line, hands over to a subcommand, and is
// the one place that turns an error into a message and an exit status (common/error.hpp, README
// "Exit status").

#include <algorithm>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/error.hpp"
#include "common/name_suggestion.hpp"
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

// CLI11 answers `hilemu frobnicate --help` with the main help and exit 0 (help is handled before the
// stray word is reported) and `hilemu frobnicate` with "A subcommand is required". So, before parsing,
// the word where a required subcommand stands must name one: else a usage error (exit 2) listing
// the known ones, whatever follows.
void check_subcommand_names(CLI::App& app, int argc, char** argv) {
  CLI::App* current = &app;
  std::string path = "hilemu";
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--" || current->get_require_subcommand_min() == 0) return;
    if (word.size() > 1 && word[0] == '-') {
      // An option of this level; its value, when it takes one and is not given as --name=value, is the next word.
      const auto equals = word.find('=');
      const CLI::Option* option = current->get_option_no_throw(word.substr(0, equals));
      if (option != nullptr && option->get_items_expected_max() > 0 && equals == std::string::npos) ++i;
      continue;
    }
    const std::vector<CLI::App*> known = current->get_subcommands([](CLI::App*) { return true; });
    const auto chosen = std::find_if(known.begin(), known.end(), [&](CLI::App* sub) { return sub->check_name(word); });
    if (chosen == known.end()) {
      std::string names;
      hilemu::common::NameSuggester suggester(word);
      for (const CLI::App* sub : known) {
        names += (names.empty() ? "" : ", ") + sub->get_name();
        suggester.consider(sub->get_name());
      }
      const std::vector<std::string> close = suggester.best(1);
      throw hilemu::UsageError("unknown command '" + word + "'" +
                               (close.empty() ? std::string{} : " (did you mean '" + close.front() + "'?)") +
                               "; the commands of " + path + " are " + names + " (" + path + " --help)");
    }
    current = *chosen;
    path += " " + current->get_name();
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
    hilemu::hil::add_log_command(app);
    hilemu::hil::add_ctl_command(app);
    hilemu::hil::add_sweep_command(app);
    check_subcommand_names(app, argc, argv);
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
