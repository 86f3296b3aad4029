// hilemu run: the live emulator on a SocketCAN interface.
//
//   hilemu run --iface vcan0                               shipped vehicle, DBC and mapping
//   hilemu run --iface can0 --vehicle volvo_s90 --speed 80 --priority 80 --cpu 3 --mlock
//   hilemu run --dbc my.dbc --mapping my.mapping.toml --check     resolve the mapping and exit
//   hilemu run --iface vcan0 --record drive1/                     record for hilemu replay (recorder.hpp)
//
// Stops on SIGINT/SIGTERM (or after --duration) and prints the timing and health summary.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "can_io/transport_error.hpp"
#include "common/error.hpp"
#include "realtime/stop_flag.hpp"
#include "tools/hilemu/commands.hpp"
#include "hil/live/live_runner.hpp"
#include "hil/live/run_summary.hpp"
#include "hil/mapping_file.hpp"
#include "hil/live/notice_log.hpp"
#include "hil/replay/recorder.hpp"
#include "hil/replay/recording.hpp"
#include "hil/bus_interfaces.hpp"
#include "hil/live/socketcan_ports.hpp"
#include "hil/session.hpp"
#include "hil/session_setup.hpp"

namespace hilemu::hil {
namespace {

struct RunArguments {
  SetupOptions setup;
  std::vector<std::string> interfaces;  // --iface [BUS=]IFACE
  std::optional<double> duration;
  std::string log_level = "info";
  std::optional<int> priority;
  std::vector<int> cpus;
  bool mlock = false;
  std::optional<int> cpu_latency_us;
  unsigned long timer_slack_ns = 1;
  bool wait_for_interface = false;
  bool check = false;
  std::string summary_json;
  std::string record;
  std::size_t record_buffer = 1 << 16;
};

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

  const Setup setup = load_setup(arguments.setup);
  for (const std::string& warning : setup.warnings) logger->warn("{}", warning);
  const SignalMapping& mapping = *setup.mapping;
  NoticeLog notices(mapping, logger);
  std::unique_ptr<Session> session_owner = setup.make_session(&notices);
  Session& session = *session_owner;
  for (const std::string& warning : session.warnings()) logger->warn("{}", warning);

  if (arguments.check) {
    std::cout << fmt::format("database {} ({} messages)\n", setup.dbc_path.string(), setup.database->messages().size());
    std::cout << describe(mapping);
    std::cout << fmt::format("vehicle {} ({}), step {:g} ms\n", arguments.setup.vehicle,
                             setup.model_kind() == emulator::ModelKind::bicycle ? "bicycle" : "two-track",
                             arguments.setup.step * 1e3);
    for (std::size_t index = 0; index < mapping.outputs.size(); ++index) {
      std::cout << fmt::format("  {} every {} ticks, phase {}\n", mapping.outputs[index].name,
                               session.outputs().period_ticks(index), session.outputs().phase_ticks(index));
    }
    return 0;
  }

  const std::vector<std::string> interfaces = resolve_interfaces(mapping.buses, arguments.interfaces);
  std::vector<can_io::BusOptions> buses;
  for (const std::string& interface : interfaces) {
    can_io::BusOptions& bus = buses.emplace_back();
    bus.interface = interface;
    bus.require_interface = !arguments.wait_for_interface;
    bus.logger = logger;
  }
  LiveOptions live;
  if (arguments.duration) {
    if (*arguments.duration <= 0) throw UsageError("--duration must be positive");
    live.tick_limit = static_cast<std::uint64_t>(std::llround(*arguments.duration / arguments.setup.step));
  }
  live.tuning.lock_memory = arguments.mlock;
  live.tuning.fifo_priority = arguments.priority;
  live.tuning.cpus = arguments.cpus;
  live.tuning.cpu_latency_us = arguments.cpu_latency_us;
  if (arguments.timer_slack_ns > 0) live.tuning.timer_slack_ns = arguments.timer_slack_ns;
  std::unique_ptr<Recorder> recorder;
  if (!arguments.record.empty()) {
    RecorderOptions record;
    record.directory = arguments.record;
    record.step = session.step();
    record.buffer_entries = arguments.record_buffer;
    recorder = std::make_unique<Recorder>(record, make_recording_config(setup, interfaces));
  }
  LiveRunner runner(session, live, logger, recorder.get());
  realtime::StopOnSignals stop_on_signals(runner.stop_flag());

  std::vector<std::string> bound;
  for (std::size_t channel = 0; channel < interfaces.size(); ++channel) {
    bound.push_back(mapping.buses.size() == 1
                        ? interfaces[channel]
                        : fmt::format("{} ({})", interfaces[channel], mapping.buses[channel].name));
  }
  logger->info("hilemu run: {} on {}, step {:g} ms, {} inputs, {} outputs ({}, {}){}; Ctrl-C stops",
               arguments.setup.vehicle, fmt::join(bound, ", "), arguments.setup.step * 1e3, mapping.inputs.size(),
               mapping.outputs.size(), setup.dbc_path.filename().string(), setup.mapping_path.filename().string(),
               recorder ? "; recording into " + arguments.record : std::string());
  notices.start();
  LiveResult result;
  try {
    SocketCanPorts ports(std::move(buses), live.receive_capacity);
    result = runner.run(ports.ports());
    ports.add_statistics(result);
  } catch (const can_io::TransportError&) {
    notices.stop();
    if (recorder && recorder->stop("error").ticks == 0) {
      // Nothing ran: leave no half recording behind (the directory may be used again).
      for (const std::string_view name :
           {recording_config_file, recording_input_file, recording_output_file, recording_ticks_file}) {
        std::filesystem::remove(std::filesystem::path(arguments.record) / name);
      }
    }
    throw;
  }
  notices.stop();
  std::optional<RecorderStatistics> recorded;
  if (recorder) {
    recorded = recorder->stop(result.loop.reason == realtime::StopReason::tick_limit_reached ? "duration" : "signal");
  }
  Summary summary = run_summary(session, result);
  int status = exit_code(ExitStatus::success);
  if (recorded) {
    summary.section("recording", "recorded into " + arguments.record)
        .text("directory", "directory", arguments.record)
        .count("frames_received", "frames received", recorded->frames_received)
        .count("frames_sent", "frames sent", recorded->frames_sent)
        .count("ticks", "ticks", recorded->ticks)
        .count("dropped_ticks", "ticks dropped", recorded->dropped_ticks)
        .count("dropped_frames", "frames dropped", recorded->dropped_frames)
        .count("write_errors", "write errors", recorded->write_errors);
    if (recorded->dropped_ticks != 0 || recorded->dropped_frames != 0 || recorded->write_errors != 0) {
      std::cerr << fmt::format(
          "hilemu run: THE RECORDING IS INCOMPLETE: {} ticks ({} frames) were not recorded "
          "(the recorder's buffer of {} entries was full; raise --record-buffer), {} write "
          "errors; a replay of {} will not match\n",
          recorded->dropped_ticks, recorded->dropped_frames, arguments.record_buffer, recorded->write_errors,
          arguments.record);
      status = exit_code(ExitStatus::check_failed);
    }
  }
  std::cout << summary.render_text() << std::flush;
  if (!arguments.summary_json.empty()) {
    std::ofstream file(arguments.summary_json);
    file << summary.render_json();
    if (!file.flush()) throw Error(arguments.summary_json + ": cannot write the summary");
  }
  return status;
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto arguments = std::make_shared<RunArguments>();
  auto* command = app.add_subcommand("run", "run the live emulator on a SocketCAN interface (vcan0, can0, ...)");
  command->add_option("--vehicle", arguments->setup.vehicle, "preset name or TOML file")->capture_default_str();
  command->add_option("--model", arguments->setup.model, "override the preset's model: two_track or bicycle");
  command->add_option("--step", arguments->setup.step, "fixed step in s (0.0001 to 0.01)")->capture_default_str();
  command->add_option("--iface", arguments->interfaces,
                      "SocketCAN interface of a bus, as BUS=IFACE (repeatable; default: the mapping's [buses], vcan0 "
                      "for a one-bus mapping), or IFACE for a one-bus mapping");
  command->add_option("--dbc", arguments->setup.dbc, "DBC database (default: the shipped dbc/hilemu_vehicle.dbc)");
  command->add_option("--mapping", arguments->setup.mapping,
                      "signal mapping TOML (default: <dbc name>.mapping.toml next to the DBC)");
  command->add_option("--speed", arguments->setup.speed_kmh, "initial speed in km/h")->capture_default_str();
  command->add_option("--friction", arguments->setup.friction,
                      "road friction coefficient, all wheels (default: preset's 1.0)");
  command->add_option("--steering-mode", arguments->setup.steering_mode,
                      "wheel_angle or driver_torque (default: the mapping's)");
  command->add_option("--duration", arguments->duration, "stop after this many seconds");
  command->add_option("--log-level", arguments->log_level, "trace, debug, info, warn, error, off")
      ->capture_default_str();
  command->add_option("--priority", arguments->priority, "SCHED_FIFO priority 1..99 for the loop thread")
      ->check(CLI::Range(1, 99));
  command->add_option("--cpu", arguments->cpus, "pin the loop thread to these CPUs")->delimiter(',');
  command->add_flag("--mlock", arguments->mlock, "lock all memory (mlockall) before the loop starts");
  command->add_option("--cpu-latency-us", arguments->cpu_latency_us,
                      "hold a PM QoS CPU latency request (e.g. 0) while running");
  command
      ->add_option("--timer-slack-ns", arguments->timer_slack_ns,
                   "timer slack of the loop thread (0: keep the kernel's 50 us)")
      ->capture_default_str();
  command->add_flag("--wait-for-interface", arguments->wait_for_interface,
                    "start even if the interface does not exist yet (attach when it appears)");
  command->add_flag("--check", arguments->check, "load the database, mapping and vehicle, print the mapping and exit");
  command->add_option("--summary-json", arguments->summary_json, "write the exit summary as JSON to this file");
  command->add_option("--record", arguments->record,
                      "record every frame received and sent, the ticks and the set-up into this new directory "
                      "(replay it with hilemu replay DIR --check; docs/replay.md)");
  command
      ->add_option("--record-buffer", arguments->record_buffer,
                   "entries of the recorder's ring between the loop and the writer thread (one per frame)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{64}, std::size_t{1} << 26));
  command->callback([arguments] { command_exit_status() = run(*arguments); });
}

}  // namespace hilemu::hil
