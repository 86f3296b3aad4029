// hilemu run: the live emulator on a SocketCAN interface.
//
//   hilemu run --iface vcan0                               shipped vehicle, DBC and mapping
//   hilemu run --iface can0 --vehicle volvo_s90 --speed 80 --priority 80 --cpu 3 --mlock
//   hilemu run --dbc my.dbc --mapping my.mapping.toml --check     resolve the mapping and exit
//   hilemu run --iface vcan0 --record drive1/                     record for hilemu replay (recorder.hpp)
//   hilemu run --iface vcan0 --lock-step --lock-step-timeout 5000  software in the loop (virtual clock)
//   hilemu run --iface vcan0 --scenario split_mu_braking --road split_mu   a manoeuvre on a road file
//   hilemu run --iface vcan0 --control /tmp/hilemu.sock                  live control (hilemu ctl, docs/control.md)
//
// Stops on SIGINT/SIGTERM (or after --duration) and prints the timing and health summary.

#include <chrono>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "common/error.hpp"
#include "hil/live/live_run.hpp"
#include "tools/hilemu/commands.hpp"

namespace hilemu::hil {
namespace {

struct RunArguments {
  LiveRunRequest request;
  unsigned long timer_slack_ns = 1;  // 0: keep the kernel's
  std::string log_level = "info";
  bool check = false;
  std::string summary_json;
  std::string junit;  // --junit FILE: the scenario's verdict as JUnit XML
  bool lock_step = false;
  long lock_step_timeout_ms = 1000;
  std::vector<std::string> scenario_options;  // NAME=VALUE
};

// --scenario-option NAME=VALUE, as `hilemu scenario NAME --NAME VALUE` takes it (units there).
void parse_scenario_options(const std::vector<std::string>& given, SetupOptions& setup) {
  for (const std::string& option : given) {
    const std::size_t equals = option.find('=');
    double value = 0.0;
    std::size_t used = 0;
    bool parsed = false;
    if (equals != std::string::npos && equals > 0) {
      try {
        value = std::stod(option.substr(equals + 1), &used);
        parsed = used == option.size() - equals - 1;
      } catch (const std::exception&) {
        parsed = false;
      }
    }
    if (!parsed) throw UsageError("--scenario-option: '" + option + "' is not NAME=NUMBER (e.g. speed=80)");
    std::string name = option.substr(0, equals);
    if (name.starts_with("--")) name.erase(0, 2);
    setup.scenario_options[name] = value;
  }
}

int run(const RunArguments& arguments) {
  auto logger = spdlog::stderr_color_mt("hilemu-run");
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  const auto level = spdlog::level::from_str(arguments.log_level);
  if (level == spdlog::level::off && arguments.log_level != "off") {
    throw UsageError("--log-level: '" + arguments.log_level +
                     "' is not one of trace, debug, info, warn, error, critical, off");
  }
  logger->set_level(level);
  spdlog::set_default_logger(logger);
  if (!arguments.scenario_options.empty() && arguments.request.setup.scenario.empty()) {
    throw UsageError("--scenario-option needs --scenario NAME");
  }
  if (!arguments.junit.empty() && arguments.request.setup.scenario.empty()) {
    throw UsageError("--junit needs --scenario NAME (it reports the scenario's verdict)");
  }
  if (arguments.check) {
    LiveRunRequest request = arguments.request;
    parse_scenario_options(arguments.scenario_options, request.setup);
    std::cout << describe_setup(request, logger);
    return exit_code(ExitStatus::success);
  }
  LiveRunRequest request = arguments.request;
  if (arguments.timer_slack_ns > 0) request.tuning.timer_slack_ns = arguments.timer_slack_ns;
  if (arguments.lock_step) request.lock_step_timeout = std::chrono::milliseconds(arguments.lock_step_timeout_ms);
  parse_scenario_options(arguments.scenario_options, request.setup);
  const LiveRunOutcome outcome = run_live(request, logger);
  std::cout << outcome.summary.render_text() << std::flush;
  if (!outcome.model_fault.empty()) std::cerr << outcome.model_fault << '\n';
  if (!arguments.summary_json.empty()) {
    std::ofstream file(arguments.summary_json);
    file << outcome.summary.render_json();
    if (!file.flush()) throw Error(arguments.summary_json + ": cannot write the summary");
  }
  if (!arguments.junit.empty()) {
    std::ofstream file(arguments.junit);
    file << outcome.junit_xml;
    if (!file.flush()) throw Error(arguments.junit + ": cannot write the JUnit report");
  }
  return outcome.exit_status;
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto arguments = std::make_shared<RunArguments>();
  auto* command = app.add_subcommand("run", "run the live emulator on a SocketCAN interface (vcan0, can0, ...)");
  command->add_option("--vehicle", arguments->request.setup.vehicle, "preset name or TOML file")
      ->check(not_empty)
      ->capture_default_str();
  command->add_option("--model", arguments->request.setup.model, "override the preset's model: two_track or bicycle");
  command->add_option("--step", arguments->request.setup.step, "fixed step in s (0.0001 to 0.01)")
      ->capture_default_str();
  command->add_option("--iface", arguments->request.interfaces,
                      "SocketCAN interface of a bus, as BUS=IFACE (repeatable; default: the mapping's [buses], vcan0 "
                      "for a one-bus mapping), or IFACE for a one-bus mapping");
  command
      ->add_option("--dbc", arguments->request.setup.dbc, "DBC database (default: the shipped dbc/hilemu_vehicle.dbc)")
      ->check(not_empty);
  command
      ->add_option("--mapping", arguments->request.setup.mapping,
                   "signal mapping TOML (default: <dbc name>.mapping.toml next to the DBC)")
      ->check(not_empty);
  command->add_option("--speed", arguments->request.setup.speed_kmh, "initial speed in km/h")->capture_default_str();
  command->add_option("--friction", arguments->request.setup.friction,
                      "road friction coefficient, all wheels (default: preset's 1.0)");
  command
      ->add_option("--faults", arguments->request.setup.faults,
                   "fault schedule (TOML, docs/faults.md): faults on what hilemu sends and receives, by tick; "
                   "kept in the recording")
      ->check(not_empty)
      ->type_name("FILE");
  command
      ->add_option("--road", arguments->request.setup.road,
                   "road file or shipped road name: friction per wheel path, grade and bank by distance "
                   "(docs/road.md, Live); excludes --friction")
      ->check(not_empty);
  command->add_option("--steering-mode", arguments->request.setup.steering_mode,
                      "wheel_angle or driver_torque (default: the mapping's)");
  command->add_option("--duration", arguments->request.duration, "stop after this many seconds");
  command->add_option("--log-level", arguments->log_level, "trace, debug, info, warn, error, off")
      ->capture_default_str();
  command
      ->add_option("--priority", arguments->request.tuning.fifo_priority,
                   "SCHED_FIFO priority 1..99 for the loop thread")
      ->check(CLI::Range(1, 99));
  command->add_option("--cpu", arguments->request.tuning.cpus, "pin the loop thread to these CPUs")->delimiter(',');
  command->add_flag("--mlock", arguments->request.tuning.lock_memory,
                    "lock all memory (mlockall) before the loop starts");
  command->add_option("--cpu-latency-us", arguments->request.tuning.cpu_latency_us,
                      "hold a PM QoS CPU latency request (e.g. 0) while running");
  command
      ->add_option("--timer-slack-ns", arguments->timer_slack_ns,
                   "timer slack of the loop thread (0: keep the kernel's 50 us)")
      ->capture_default_str();
  command->add_flag("--wait-for-interface", arguments->request.wait_for_interface,
                    "start even if the interface does not exist yet (attach when it appears)");
  command->add_flag("--lock-step", arguments->lock_step,
                    "software in the loop: a virtual clock; each tick waits for the ECU's frames it expects "
                    "(docs/realtime.md, Lock-step)");
  command
      ->add_option("--lock-step-timeout", arguments->lock_step_timeout_ms,
                   "ms of wall time a lock-step tick waits for the ECU before it runs without (counted)")
      ->capture_default_str()
      ->check(CLI::Range(1L, 3'600'000L));
  command
      ->add_option("--scenario", arguments->request.setup.scenario,
                   "drive a manoeuvre of `hilemu scenario --list` with its built-in driver inside the session; "
                   "the run ends with the manoeuvre unless --duration (docs/manoeuvres.md, Live)")
      ->check(not_empty);
  command->add_option("--scenario-option", arguments->scenario_options,
                      "an option of the scenario as NAME=VALUE, in the units `hilemu scenario NAME --list` shows "
                      "(repeatable)");
  command
      ->add_option("--scenario-driver", arguments->request.setup.scenario_driver,
                   "speed controller gains of the scenario's driver: seed001 or seed002")
      ->capture_default_str();
  command->add_flag("--driver-override", arguments->request.setup.driver_override,
                    "with --scenario: inputs from the bus (driver frames) override the built-in driver while their "
                    "message is fresh");
  command
      ->add_option("--between-runs", arguments->request.setup.between_runs,
                   "with --scenario: seconds after each run (its last commands held) while the run is analysed on "
                   "a thread of its own, off the loop's; 0 analyses it inside the tick that ends it")
      ->capture_default_str();
  command->add_flag("--check", arguments->check, "load the database, mapping and vehicle, print the mapping and exit");
  command->add_option("--summary-json", arguments->summary_json, "write the exit summary as JSON to this file")
      ->check(not_empty);
  command
      ->add_option("--junit", arguments->junit,
                   "with --scenario: write its verdict as JUnit XML to this file (one test case per criterion, "
                   "e.g. each FMVSS 126 run; for CI servers); the exit status is unchanged")
      ->check(not_empty);
  CLI::Option* record =
      command
          ->add_option("--record", arguments->request.record,
                       "record every frame received and sent, the ticks and the set-up into this new directory "
                       "(replay it with hilemu replay DIR --check; docs/replay.md)")
          ->check(not_empty);
  command
      ->add_option("--record-format", arguments->request.record_format,
                   "the recording's frame logs: candump (input.log, output.log, what canplayer plays) or blf "
                   "(input.blf, output.blf, Vector BLF for CANoe; docs/logs.md)")
      ->capture_default_str()
      ->check(CLI::IsMember({"candump", "blf"}))
      ->needs(record);
  command
      ->add_option("--record-buffer", arguments->request.record_buffer,
                   "entries of the recorder's ring between the loop and the writer thread (one per frame)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{64}, std::size_t{1} << 26));
  command
      ->add_option("--control", arguments->request.control,
                   "serve the live control API on this Unix socket (created 0600; docs/control.md)")
      ->check(not_empty);
  CLI::Option* control_tcp =
      command
          ->add_option("--control-tcp", arguments->request.control_tcp,
                       "also serve it on TCP HOST:PORT (loopback only unless --control-allow-remote)")
          ->check(not_empty);
  // Needs --control-tcp: alone it would read as "remote control is on" while nothing listens.
  command
      ->add_flag("--control-allow-remote", arguments->request.control_allow_remote,
                 "let --control-tcp listen on a non-loopback address (anyone who reaches it controls the run)")
      ->needs(control_tcp);
  command->callback([arguments] { command_exit_status() = run(*arguments); });
}

}  // namespace hilemu::hil
