// hilemu replay: a recording or a plain candump log through a fresh session, in virtual time.
//
//   hilemu replay drive1/ --check               the recording's outputs again, byte for byte?
//   hilemu replay drive1/ --out replayed.log    the outputs of this build (e.g. a new model version)
//   hilemu replay car.log --out out.log --vehicle volvo_s90 --speed 50     a plain candump -l log
//
// Exit status: 0 done (and identical with --check), 1 --check found differences, 2 could not
// replay (bad usage, bad input: file:line:column messages on stderr).

#include <chrono>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "common/error.hpp"
#include "hil/replay/replay_input.hpp"
#include "hil/replay/replay_run.hpp"
#include "tools/hilemu/commands.hpp"

namespace hilemu::hil {
namespace {

struct ReplayArguments {
  ReplayRequest request;
  std::string summary_json;
};

void print_lines(const std::vector<std::string>& lines, const std::string& heading) {
  if (lines.empty()) return;
  std::cerr << heading << '\n';
  for (const std::string& line : lines) std::cerr << line << '\n';
}

int replay(const ReplayArguments& arguments) {
  ReplayOutcome outcome = run_replay_request(arguments.request);
  for (const std::string& warning : outcome.warnings) std::cerr << warning << '\n';
  std::ostream& report = arguments.request.out == "-" ? std::cerr : std::cout;
  report << outcome.difference << outcome.summary.render_text() << std::flush;
  if (!arguments.summary_json.empty()) {
    std::ofstream file(arguments.summary_json);
    file << outcome.summary.render_json();
    if (!file.flush()) throw Error(arguments.summary_json + ": cannot write the summary");
  }
  const SkippedLines& skipped = outcome.skipped;
  if (skipped.count > 0) {
    print_lines(skipped.listed, "hilemu replay: --lenient: lines left out:");
    if (skipped.count > skipped.listed.size()) {
      std::cerr << fmt::format("... and {} more, not listed (the first {} are)\n",
                               skipped.count - skipped.listed.size(), skipped.listed.size());
    }
    std::cerr << fmt::format("hilemu replay: {} line{} left out (--lenient)\n", skipped.count,
                             skipped.count == 1 ? "" : "s");
  }
  return outcome.exit_status;
}

}  // namespace

void add_replay_command(CLI::App& app) {
  auto arguments = std::make_shared<ReplayArguments>();
  auto* command = app.add_subcommand(
      "replay", "re-run a recording (hilemu run --record DIR) or a plain candump -l log in virtual time");
  command->add_option("source", arguments->request.source, "a recording directory, or a candump -l log of input frames")
      ->required();
  command
      ->add_option("--out", arguments->request.out,
                   "write the output frames here (candump -l, like output.log; - = stdout)")
      ->check(not_empty);
  command->add_flag("--check", arguments->request.check,
                    "compare with the recording's output.log: first difference and a summary; exit 1 if any");
  command->add_flag("--lenient", arguments->request.lenient,
                    "skip bad lines (each reported with file:line, and counted) instead of stopping at the first");
  command->add_flag("--accept-invalid-frames", arguments->request.accept_invalid_frames,
                    "plain logs: feed ids the DBC lacks and wrong lengths to the session (which counts them) "
                    "instead of refusing them");
  command
      ->add_option("--vehicle", arguments->request.vehicle,
                   "preset name or TOML file (recording: override, with a warning)")
      ->check(not_empty);
  command->add_option("--dbc", arguments->request.dbc, "DBC database (recording: override, with a warning)")
      ->check(not_empty);
  command
      ->add_option("--mapping", arguments->request.mapping, "signal mapping TOML (recording: override, with a warning)")
      ->check(not_empty);
  command->add_option("--model", arguments->request.model, "plain logs: two_track or bicycle (default: the preset's)");
  command->add_option("--step", arguments->request.step, "plain logs: fixed step in s (default 0.001)");
  command->add_option("--speed", arguments->request.speed_kmh, "plain logs: initial speed in km/h (default 0)");
  command->add_option("--friction", arguments->request.friction, "plain logs: road friction coefficient, all wheels");
  command->add_option("--steering-mode", arguments->request.steering_mode, "plain logs: wheel_angle or driver_torque");
  command
      ->add_option("--faults", arguments->request.faults,
                   "fault schedule (plain logs; recording: its own faults.toml applies by itself, this overrides "
                   "it with a warning)")
      ->check(not_empty)
      ->type_name("FILE");
  command
      ->add_option("--road", arguments->request.road,
                   "road file or shipped road name (plain logs; recording: override, with a warning)")
      ->check(not_empty);
  command->add_option("--duration", arguments->request.duration,
                      "plain logs: run this many seconds (default: up to the tick of the last frame)");
  command
      ->add_option("--reorder-window", arguments->request.reorder_window,
                   fmt::format("plain logs: replay frames up to S seconds earlier than a frame before them in "
                               "time order, refuse any further back (default {:g}; 0: the log must be in order; "
                               "a log of several buses written as they came is a little out of order)",
                               std::chrono::duration<double>(default_reorder_window).count()))
      ->type_name("S");
  command->add_option("--max-duration", arguments->request.max_duration,
                      fmt::format("refuse an input whose simulated time spans more than this many seconds (default "
                                  "{:g}: every tick is stepped, however idle; docs/replay.md)",
                                  default_max_replay_seconds));
  command->add_option("--iface", arguments->request.interfaces,
                      "interface of a bus, as BUS=IFACE (repeatable), or IFACE for a one-bus mapping: plain logs of "
                      "several buses route each line to the bus with its interface; the output lines name it "
                      "(default: the recording's, the mapping's, or a one-bus log's first)");
  command
      ->add_option("--summary-json", arguments->summary_json,
                   "write the summary (and the --check verdict) as JSON to this file")
      ->check(not_empty);
  command->add_flag("--quiet", arguments->request.quiet, "do not print the DBC and mapping warnings");
  command->callback([arguments] { command_exit_status() = replay(*arguments); });
}

}  // namespace hilemu::hil
