// hilemu run: the live emulator on a SocketCAN interface.
//
//   hilemu run --iface vcan0                               shipped vehicle, DBC and mapping
//   hilemu run --iface can0 --vehicle volvo_s90 --speed 80 --priority 80 --cpu 3 --mlock
//   hilemu run --dbc my.dbc --mapping my.mapping.toml --check     resolve the mapping and exit
//
// Stops on SIGINT/SIGTERM (or after --duration) and prints the timing and health summary.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "can_io/transport_error.hpp"
#include "dbc/diagnostic.hpp"
#include "dbc/parser.hpp"
#include "emulator/parameter_loader.hpp"
#include "emulator/vehicle.hpp"
#include "realtime/stop_flag.hpp"
#include "tools/hilemu/commands.hpp"
#include "tools/hilemu/live_runner.hpp"
#include "tools/hilemu/mapping_file.hpp"
#include "tools/hilemu/name_suggestions.hpp"
#include "tools/hilemu/notice_log.hpp"
#include "tools/hilemu/session.hpp"

namespace hilemu::app {
namespace {

namespace fs = std::filesystem;

struct RunArguments {
  std::string vehicle = "semar_t";
  std::string model;
  double step = emulator::default_step_size;
  std::string interface = "vcan0";
  std::string dbc;
  std::string mapping;
  double speed_kmh = 0.0;
  std::optional<double> friction;
  std::string steering_mode;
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
};

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The shipped database: $HILEMU_DATA_DIR/dbc, the source tree, <exe>/../share/hilemu/dbc.
fs::path default_dbc() {
  std::vector<fs::path> candidates;
  if (const char* data = std::getenv("HILEMU_DATA_DIR"); data != nullptr && *data != '\0') {
    candidates.push_back(fs::path(data) / "dbc" / "hilemu_vehicle.dbc");
  }
  candidates.push_back(fs::path(HILEMU_SOURCE_DIR) / "dbc" / "hilemu_vehicle.dbc");
  std::error_code error;
  const fs::path executable = fs::read_symlink("/proc/self/exe", error);
  if (!error) candidates.push_back(executable.parent_path().parent_path() / "share" / "hilemu" / "dbc" / "hilemu_vehicle.dbc");
  for (const fs::path& candidate : candidates) {
    if (fs::exists(candidate)) return candidate;
  }
  std::string searched;
  for (const fs::path& candidate : candidates) searched += "\n  " + candidate.string();
  throw UsageError("the shipped database hilemu_vehicle.dbc was not found; give --dbc (searched:" + searched + ")");
}

fs::path mapping_next_to(const fs::path& dbc) {
  fs::path mapping = dbc;
  mapping.replace_extension(".mapping.toml");
  return mapping;
}

emulator::ModelKind model_kind(const std::string& name) {
  if (name == "two_track") return emulator::ModelKind::two_track;
  if (name == "bicycle") return emulator::ModelKind::bicycle;
  throw UsageError("--model: unknown model '" + name + "'" + did_you_mean(name, {"two_track", "bicycle"}));
}

std::string_view to_string(InputHealth health) {
  switch (health) {
    case InputHealth::waiting: return "never received";
    case InputHealth::fresh: return "fresh";
    case InputHealth::timed_out: return "timed out";
  }
  return "?";
}

std::string summary_text(const Session& session, const LiveResult& result) {
  const SignalMapping& mapping = session.mapping();
  const double step = static_cast<double>(session.step().count()) * 1e-9;
  std::string text;
  const auto line = [&text](const std::string& part) { text += part + "\n"; };
  const char* reason = result.loop.reason == realtime::StopReason::tick_limit_reached ? "after --duration"
                                                                                       : "stopped by a signal";
  line(fmt::format("hilemu run: {} ticks of {:g} ms ({:.3f} s simulated, {} model steps), {}", result.loop.ticks_run,
                   step * 1e3, static_cast<double>(session.model_steps()) * step, session.model_steps(), reason));
  text += realtime::format_timing_summary(result.timing);
  const ReceiveStatistics& received = session.inputs().statistics();
  line(fmt::format("received: {} frames, {} applied; rejected: {} bad CRC, {} bad alive counter, {} wrong length, "
                   "{} unknown id; {} of other messages ignored",
                   received.frames, received.applied, received.bad_crc, received.bad_counter, received.wrong_length,
                   received.unknown_id, received.not_an_input));
  for (std::size_t index = 0; index < mapping.inputs.size(); ++index) {
    const InputStatistics& input = session.inputs().statistics(index);
    line(fmt::format("  {:<22} {:<14} applied {}, timeouts {}, bad CRC {}, repeated counter {}, skipped counter {}, "
                     "wrong length {}, values limited {}, invalid values {}",
                     mapping.inputs[index].name, to_string(session.inputs().health(index)), input.applied, input.timeouts,
                     input.bad_crc, input.repeated_counter, input.skipped_counter, input.wrong_length,
                     input.out_of_range_values, input.invalid_values));
  }
  std::uint64_t sent = 0;
  for (std::size_t index = 0; index < mapping.outputs.size(); ++index) sent += session.outputs().statistics(index).frames;
  line(fmt::format("encoded: {} frames, {} values saturated to their signal's range", sent,
                   session.outputs().saturated_values()));
  for (std::size_t index = 0; index < mapping.outputs.size(); ++index) {
    const OutputStatistics& output = session.outputs().statistics(index);
    if (output.saturated_values == 0 && output.not_finite_values == 0) continue;
    line(fmt::format("  {:<22} saturated {}, not finite {}", mapping.outputs[index].name, output.saturated_values,
                     output.not_finite_values));
  }
  text += describe(result);
  const emulator::VehicleOutputs& vehicle = session.vehicle_outputs();
  line(fmt::format("vehicle at the end: speed {:.2f} km/h, yaw rate {:.2f} deg/s, lateral acceleration {:.2f} m/s^2, "
                   "steering wheel {:.1f} deg, position ({:.1f}, {:.1f}) m",
                   vehicle.vehicle_speed * 3.6, vehicle.yaw_rate * 180.0 / M_PI, vehicle.lateral_acceleration,
                   vehicle.steering_wheel_angle * 180.0 / M_PI, vehicle.position_x, vehicle.position_y));
  return text;
}

nlohmann::json summary_json(const Session& session, const LiveResult& result) {
  const SignalMapping& mapping = session.mapping();
  nlohmann::json json;
  json["ticks"] = result.loop.ticks_run;
  json["model_steps"] = session.model_steps();
  json["step_s"] = static_cast<double>(session.step().count()) * 1e-9;
  json["stop_reason"] = result.loop.reason == realtime::StopReason::tick_limit_reached ? "duration" : "signal";
  json["emulator_state"] = to_string(session.status().state);
  const auto histogram = [](const realtime::HistogramSummary& summary) {
    return nlohmann::json{{"count", summary.count}, {"p50_ns", summary.p50}, {"p99_ns", summary.p99},
                          {"max_ns", summary.max}};
  };
  json["timing"] = {{"overruns", result.timing.overruns},
                    {"skipped_ticks", result.timing.skipped_ticks},
                    {"wake_latency", histogram(result.timing.wake_latency)},
                    {"compute_time", histogram(result.timing.compute_time)}};
  const ReceiveStatistics& received = session.inputs().statistics();
  json["received"] = {{"frames", received.frames},           {"applied", received.applied},
                      {"bad_crc", received.bad_crc},         {"bad_counter", received.bad_counter},
                      {"wrong_length", received.wrong_length}, {"unknown_id", received.unknown_id},
                      {"not_an_input", received.not_an_input}};
  for (std::size_t index = 0; index < mapping.inputs.size(); ++index) {
    const InputStatistics& input = session.inputs().statistics(index);
    json["inputs"][mapping.inputs[index].name] = {{"health", to_string(session.inputs().health(index))},
                                                  {"applied", input.applied},
                                                  {"timeouts", input.timeouts},
                                                  {"bad_crc", input.bad_crc},
                                                  {"repeated_counter", input.repeated_counter},
                                                  {"skipped_counter", input.skipped_counter},
                                                  {"wrong_length", input.wrong_length},
                                                  {"out_of_range_values", input.out_of_range_values},
                                                  {"invalid_values", input.invalid_values}};
  }
  for (std::size_t index = 0; index < mapping.outputs.size(); ++index) {
    const OutputStatistics& output = session.outputs().statistics(index);
    json["outputs"][mapping.outputs[index].name] = {{"frames", output.frames},
                                                    {"saturated_values", output.saturated_values},
                                                    {"not_finite_values", output.not_finite_values}};
  }
  json["bus"] = {{"frames_received", result.frames_received}, {"frames_sent", result.frames_sent}};
  for (std::size_t status = 0; status < result.send_results.size(); ++status) {
    json["bus"]["send"][can_io::to_string(static_cast<can_io::SendStatus>(status))] = result.send_results[status];
  }
  for (std::size_t kind = 0; kind < result.events.size(); ++kind) {
    json["bus"]["events"][can_io::to_string(static_cast<can_io::BusEventKind>(kind))] = result.events[kind];
  }
  if (result.bus) {
    json["bus"]["link_state"] = can_io::to_string(result.bus->link_state);
    json["bus"]["link_down_events"] = result.bus->link_down_events;
    json["bus"]["link_removed_events"] = result.bus->link_removed_events;
    json["bus"]["reattachments"] = result.bus->reattachments;
  }
  const emulator::VehicleOutputs& vehicle = session.vehicle_outputs();
  json["vehicle"] = {{"speed_m_per_s", vehicle.vehicle_speed},
                     {"yaw_rate_rad_per_s", vehicle.yaw_rate},
                     {"lateral_acceleration_m_per_s2", vehicle.lateral_acceleration},
                     {"steering_wheel_angle_rad", vehicle.steering_wheel_angle},
                     {"position_x_m", vehicle.position_x},
                     {"position_y_m", vehicle.position_y}};
  return json;
}

int run(const RunArguments& arguments) {
  auto logger = spdlog::stderr_color_mt("hilemu-run");
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  const auto level = spdlog::level::from_str(arguments.log_level);
  if (level == spdlog::level::off && arguments.log_level != "off") {
    throw UsageError("--log-level: '" + arguments.log_level + "' is not one of trace, debug, info, warn, error, critical, off");
  }
  logger->set_level(level);
  spdlog::set_default_logger(logger);

  const fs::path dbc_path = arguments.dbc.empty() ? default_dbc() : fs::path(arguments.dbc);
  dbc::LoadResult database = dbc::load_file(dbc_path.string());
  for (const auto& diagnostic : database.diagnostics) {
    if (diagnostic.severity == dbc::Severity::error) {
      std::cerr << dbc::to_string(diagnostic) << '\n';
    } else {
      logger->warn("{}", dbc::to_string(diagnostic));
    }
  }
  if (!database.ok()) {
    std::cerr << "hilemu run: " << dbc_path.string() << ": database not loaded\n";
    return 1;
  }

  fs::path mapping_path = arguments.mapping;
  if (mapping_path.empty()) {
    mapping_path = mapping_next_to(dbc_path);
    if (!fs::exists(mapping_path)) {
      throw UsageError(fmt::format("no mapping for {}: give --mapping FILE (or put {} next to it; see docs/mapping.md)",
                                   dbc_path.string(), mapping_path.filename().string()));
    }
  }
  MappingLoadResult loaded = load_mapping(mapping_path, *database.database);
  for (const std::string& warning : loaded.warnings) logger->warn("{}", warning);
  if (!loaded.ok()) {
    for (const std::string& error : loaded.errors) std::cerr << error << '\n';
    std::cerr << fmt::format("hilemu run: {}: {} error{}; mapping not loaded\n", mapping_path.string(),
                             loaded.errors.size(), loaded.errors.size() == 1 ? "" : "s");
    return 1;
  }
  const SignalMapping& mapping = *loaded.mapping;

  emulator::VehicleParameters parameters;
  try {
    parameters = emulator::load_preset(arguments.vehicle);
  } catch (const emulator::ParameterError& error) {
    std::cerr << error.what() << '\n';
    return 1;
  }
  std::optional<emulator::ModelKind> kind;
  if (!arguments.model.empty()) kind = model_kind(arguments.model);
  std::optional<emulator::Vehicle> vehicle;
  try {
    vehicle.emplace(parameters, arguments.step, kind);
  } catch (const std::invalid_argument& error) {
    throw UsageError(std::string("--step: ") + error.what());
  }

  SessionOptions options;
  options.initial_speed = arguments.speed_kmh / 3.6;
  options.friction_coefficient = arguments.friction;
  if (!arguments.steering_mode.empty()) {
    if (arguments.steering_mode == "wheel_angle") {
      options.steering_mode = emulator::SteeringInputMode::wheel_angle;
    } else if (arguments.steering_mode == "driver_torque") {
      options.steering_mode = emulator::SteeringInputMode::driver_torque;
    } else {
      throw UsageError("--steering-mode: '" + arguments.steering_mode + "' is not wheel_angle nor driver_torque" +
                       did_you_mean(arguments.steering_mode, {"wheel_angle", "driver_torque"}));
    }
  }
  NoticeLog notices(mapping, logger);
  Session session(*database.database, mapping, std::move(*vehicle), options, &notices);
  for (const std::string& warning : session.warnings()) logger->warn("{}", warning);

  if (arguments.check) {
    std::cout << fmt::format("database {} ({} messages)\n", dbc_path.string(), database.database->messages().size());
    std::cout << describe(mapping);
    std::cout << fmt::format("vehicle {} ({}), step {:g} ms\n", arguments.vehicle,
                             kind.value_or(parameters.model) == emulator::ModelKind::bicycle ? "bicycle" : "two-track",
                             arguments.step * 1e3);
    for (std::size_t index = 0; index < mapping.outputs.size(); ++index) {
      std::cout << fmt::format("  {} every {} ticks, phase {}\n", mapping.outputs[index].name,
                               session.outputs().period_ticks(index), session.outputs().phase_ticks(index));
    }
    return 0;
  }

  LiveOptions live;
  live.bus.interface = arguments.interface;
  live.bus.require_interface = !arguments.wait_for_interface;
  if (arguments.duration) {
    if (*arguments.duration <= 0) throw UsageError("--duration must be positive");
    live.tick_limit = static_cast<std::uint64_t>(std::llround(*arguments.duration / arguments.step));
  }
  live.tuning.lock_memory = arguments.mlock;
  live.tuning.fifo_priority = arguments.priority;
  live.tuning.cpus = arguments.cpus;
  live.tuning.cpu_latency_us = arguments.cpu_latency_us;
  if (arguments.timer_slack_ns > 0) live.tuning.timer_slack_ns = arguments.timer_slack_ns;
  LiveRunner runner(session, live, logger);
  realtime::StopOnSignals stop_on_signals(runner.stop_flag());

  logger->info("hilemu run: {} on {}, step {:g} ms, {} inputs, {} outputs ({}, {}); Ctrl-C stops",
               arguments.vehicle, arguments.interface, arguments.step * 1e3, mapping.inputs.size(),
               mapping.outputs.size(), dbc_path.filename().string(), mapping_path.filename().string());
  notices.start();
  LiveResult result;
  try {
    result = runner.run();
  } catch (const can_io::TransportError& error) {
    notices.stop();
    std::cerr << "hilemu run: " << error.what() << '\n';
    return 1;
  }
  notices.stop();
  std::cout << summary_text(session, result) << std::flush;
  if (!arguments.summary_json.empty()) {
    std::ofstream file(arguments.summary_json);
    file << summary_json(session, result).dump(2) << '\n';
    if (!file) {
      std::cerr << "hilemu run: cannot write " << arguments.summary_json << '\n';
      return 1;
    }
  }
  return 0;
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto arguments = std::make_shared<RunArguments>();
  auto* command = app.add_subcommand("run", "run the live emulator on a SocketCAN interface (vcan0, can0, ...)");
  command->add_option("--vehicle", arguments->vehicle, "preset name or TOML file")->capture_default_str();
  command->add_option("--model", arguments->model, "override the preset's model: two_track or bicycle");
  command->add_option("--step", arguments->step, "fixed step in s (0.0001 to 0.01)")->capture_default_str();
  command->add_option("--iface", arguments->interface, "SocketCAN interface")->capture_default_str();
  command->add_option("--dbc", arguments->dbc, "DBC database (default: the shipped dbc/hilemu_vehicle.dbc)");
  command->add_option("--mapping", arguments->mapping,
                      "signal mapping TOML (default: <dbc name>.mapping.toml next to the DBC)");
  command->add_option("--speed", arguments->speed_kmh, "initial speed in km/h")->capture_default_str();
  command->add_option("--friction", arguments->friction, "road friction coefficient, all wheels (default: preset's 1.0)");
  command->add_option("--steering-mode", arguments->steering_mode,
                      "wheel_angle or driver_torque (default: the mapping's)");
  command->add_option("--duration", arguments->duration, "stop after this many seconds");
  command->add_option("--log-level", arguments->log_level, "trace, debug, info, warn, error, off")->capture_default_str();
  command->add_option("--priority", arguments->priority, "SCHED_FIFO priority 1..99 for the loop thread")
      ->check(CLI::Range(1, 99));
  command->add_option("--cpu", arguments->cpus, "pin the loop thread to these CPUs")->delimiter(',');
  command->add_flag("--mlock", arguments->mlock, "lock all memory (mlockall) before the loop starts");
  command->add_option("--cpu-latency-us", arguments->cpu_latency_us,
                      "hold a PM QoS CPU latency request (e.g. 0) while running");
  command->add_option("--timer-slack-ns", arguments->timer_slack_ns,
                      "timer slack of the loop thread (0: keep the kernel's 50 us)")->capture_default_str();
  command->add_flag("--wait-for-interface", arguments->wait_for_interface,
                    "start even if the interface does not exist yet (attach when it appears)");
  command->add_flag("--check", arguments->check, "load the database, mapping and vehicle, print the mapping and exit");
  command->add_option("--summary-json", arguments->summary_json, "write the exit summary as JSON to this file");
  command->callback([arguments] {
    try {
      command_exit_status() = run(*arguments);
    } catch (const UsageError& error) {
      std::cerr << "hilemu run: " << error.what() << '\n';
      command_exit_status() = 2;
    }
  });
}

}  // namespace hilemu::app
