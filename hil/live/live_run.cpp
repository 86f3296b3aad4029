#include "hil/live/live_run.hpp"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "can_io/transport_error.hpp"
#include "common/error.hpp"
#include "hil/bus_interfaces.hpp"
#include "hil/control/command_channel.hpp"
#include "hil/control/control_endpoint.hpp"
#include "hil/live/live_runner.hpp"
#include "hil/live/notice_log.hpp"
#include "hil/live/run_summary.hpp"
#include "hil/live/socketcan_ports.hpp"
#include "hil/mapping_file.hpp"
#include "hil/model_fault_report.hpp"
#include "hil/scenario_report.hpp"
#include "hil/replay/recorder.hpp"
#include "hil/replay/recording.hpp"
#include "hil/session.hpp"
#include "realtime/stop_flag.hpp"

namespace hilemu::hil {

std::string describe_setup(const LiveRunRequest& request, const std::shared_ptr<spdlog::logger>& logger) {
  const SetupOptions& options = request.setup;
  const Setup setup = load_setup(options);
  for (const std::string& warning : setup.warnings) logger->warn("{}", warning);
  const SignalMapping& mapping = *setup.mapping;
  const std::unique_ptr<Session> session = setup.make_session();
  for (const std::string& warning : session->warnings()) logger->warn("{}", warning);
  std::string text =
      fmt::format("database {} ({} messages)\n", setup.dbc_path.string(), setup.database->messages().size());
  text += describe(mapping);
  const std::vector<std::string> interfaces = resolve_interfaces(mapping.buses, request.interfaces);
  text += "interfaces of this run (the mapping's, or --iface):";
  for (std::size_t channel = 0; channel < interfaces.size(); ++channel) {
    text += fmt::format(" {}={}", mapping.buses[channel].name, interfaces[channel]);
  }
  text += "\n";
  text += fmt::format("vehicle {} ({}), step {:g} ms\n", options.vehicle,
                      setup.model_kind() == emulator::ModelKind::bicycle ? "bicycle" : "two-track", options.step * 1e3);
  if (const auto& scenario = setup.session_options.scenario) {
    text +=
        fmt::format("scenario {} ({}{} phases, at most {:g} s, from {:g} km/h), speed controller {}\n", scenario->name,
                    scenario->series ? "a series of runs, the vehicle reset between them; first: " : "",
                    scenario->first_run.phases.size(), scenario->first_run.longest_duration(),
                    scenario->first_run.initial_speed * 3.6, options.scenario_driver);
  }
  if (!setup.road_path.empty()) text += fmt::format("road {}\n", setup.road_path.string());
  for (std::size_t index = 0; index < mapping.outputs.size(); ++index) {
    text += fmt::format("  {} every {} ticks, phase {}\n", mapping.outputs[index].name,
                        session->outputs().period_ticks(index), session->outputs().phase_ticks(index));
  }
  return text;
}

LiveRunOutcome run_live(const LiveRunRequest& request, const std::shared_ptr<spdlog::logger>& logger) {
  const Setup setup = load_setup(request.setup);
  for (const std::string& warning : setup.warnings) logger->warn("{}", warning);
  const SignalMapping& mapping = *setup.mapping;
  NoticeLog notices(mapping, logger);
  std::unique_ptr<Session> session_owner = setup.make_session(&notices);
  Session& session = *session_owner;
  for (const std::string& warning : session.warnings()) logger->warn("{}", warning);

  const std::vector<std::string> interfaces = resolve_interfaces(mapping.buses, request.interfaces);
  std::vector<can_io::BusOptions> buses;
  for (const std::string& interface : interfaces) {
    can_io::BusOptions& bus = buses.emplace_back();
    bus.interface = interface;
    bus.require_interface = !request.wait_for_interface;
    bus.logger = logger;
  }
  LiveOptions live;
  if (request.duration) {
    if (*request.duration <= 0) throw UsageError("--duration must be positive");
    live.tick_limit = static_cast<std::uint64_t>(std::llround(*request.duration / request.setup.step));
  }
  live.tuning = request.tuning;
  live.stop_when_manoeuvre_ends = !request.duration;
  if (request.lock_step_timeout) {
    if (request.lock_step_timeout->count() <= 0) throw UsageError("--lock-step-timeout must be positive");
    live.lock_step_timeout = *request.lock_step_timeout;
  }
  std::unique_ptr<Recorder> recorder;
  if (!request.record.empty()) {
    RecorderOptions record;
    record.directory = request.record;
    record.step = session.step();
    record.buffer_entries = request.record_buffer;
    record.wait_when_full = live.lock_step_timeout.has_value();
    record.fault_schedule = setup.faults_bytes;
    RecordingConfig config = make_recording_config(setup, interfaces);
    config.log_format = request.record_format;
    recorder = std::make_unique<Recorder>(record, std::move(config));
  }
  std::unique_ptr<control::CommandChannel> commands;
  std::unique_ptr<control::ControlEndpoint> endpoint;
  if (!request.control.empty() || !request.control_tcp.empty()) {
    commands = std::make_unique<control::CommandChannel>();
    control::EndpointOptions endpoint_options;
    endpoint_options.socket_path = request.control;
    endpoint_options.tcp = request.control_tcp;
    endpoint_options.allow_remote = request.control_allow_remote;
    endpoint = std::make_unique<control::ControlEndpoint>(endpoint_options, setup, *commands);
    live.control = commands.get();
    logger->info("control API on {}{}", request.control.empty() ? std::string() : request.control,
                 endpoint->tcp_port()
                     ? fmt::format("{}tcp {}:{}", request.control.empty() ? "" : " and ",
                                   request.control_tcp.substr(0, request.control_tcp.rfind(':')), *endpoint->tcp_port())
                     : std::string());
  }
  LiveRunner runner(session, live, logger, recorder.get());
  realtime::StopOnSignals stop_on_signals(runner.stop_flag());

  std::vector<std::string> bound;
  for (std::size_t channel = 0; channel < interfaces.size(); ++channel) {
    bound.push_back(mapping.buses.size() == 1
                        ? interfaces[channel]
                        : fmt::format("{} ({})", interfaces[channel], mapping.buses[channel].name));
  }
  logger->info(
      "hilemu run: {} on {}, step {:g} ms, {} inputs, {} outputs ({}, {}){}{}; Ctrl-C stops", request.setup.vehicle,
      fmt::join(bound, ", "), request.setup.step * 1e3, mapping.inputs.size(), mapping.outputs.size(),
      setup.dbc_path.filename().string(), setup.mapping_path.filename().string(),
      (setup.session_options.scenario ? "; scenario " + setup.session_options.scenario->name : std::string()) +
          (setup.road_path.empty() ? std::string() : "; road " + setup.road_path.filename().string()) +
          (live.lock_step_timeout ? fmt::format("; lock-step (timeout {} ms)", request.lock_step_timeout->count())
                                  : std::string()),
      recorder ? "; recording into " + request.record : std::string());
  notices.start();
  LiveResult result;
  try {
    SocketCanPorts ports(std::move(buses), live.receive_capacity);
    result = runner.run(ports.ports());
    ports.add_statistics(result);
  } catch (const can_io::TransportError&) {
    endpoint.reset();
    notices.stop();
    if (recorder && recorder->stop("error").ticks == 0) {
      // Nothing ran: leave no half recording behind (the directory may be used again).
      for (const std::string_view name : recording_file_names) {
        std::filesystem::remove(std::filesystem::path(request.record) / name);
      }
    }
    throw;
  }
  // The answers given (the `stop` command's too) are written before the endpoint closes.
  if (endpoint) endpoint->close();
  notices.stop();
  std::optional<RecorderStatistics> recorded;
  if (recorder) {
    recorded = recorder->stop(result.stopped_by_control                                             ? "control"
                              : result.loop.reason == realtime::StopReason::tick_limit_reached      ? "duration"
                              : result.loop.reason == realtime::StopReason::callback_returned_false ? "manoeuvre"
                                                                                                    : "signal");
  }
  LiveRunOutcome outcome{run_summary(session, result), exit_code(ExitStatus::success), {}, {}};
  Summary& summary = outcome.summary;
  if (commands) {
    summary.section("control", "control API")
        .count("commands_applied", "commands applied", commands->commands_applied())
        .count("commands_refused", "refused by the session", commands->commands_refused())
        .count("markers", "markers", commands->markers())
        .count("connections", "connections", endpoint->statistics().connections)
        .count("refused_connections", "connections refused (too many)", endpoint->statistics().refused_connections)
        .count("requests", "requests", endpoint->statistics().requests)
        .count("bad_requests", "bad requests", endpoint->statistics().bad_requests)
        .count("busy", "answered busy", endpoint->statistics().busy);
  }
  if (recorded) {
    summary.section("recording", "recorded into " + request.record)
        .text("directory", "directory", request.record)
        .count("frames_received", "frames received", recorded->frames_received)
        .count("frames_sent", "frames sent", recorded->frames_sent)
        .count("ticks", "ticks", recorded->ticks)
        .count("dropped_ticks", "ticks dropped", recorded->dropped_ticks)
        .count("dropped_frames", "frames dropped", recorded->dropped_frames)
        .count("commands", "control commands", recorded->commands)
        .count("dropped_commands", "control commands dropped", recorded->dropped_commands)
        .count("write_errors", "write errors", recorded->write_errors);
    if (recorded->dropped_ticks != 0 || recorded->dropped_frames != 0 || recorded->write_errors != 0) {
      logger->error(
          "THE RECORDING IS INCOMPLETE: {} ticks ({} frames) were not recorded "
          "(the recorder's buffer of {} entries was full; raise --record-buffer), {} write "
          "errors; a replay of {} will not match",
          recorded->dropped_ticks, recorded->dropped_frames, request.record_buffer, recorded->write_errors,
          request.record);
      outcome.exit_status = exit_code(ExitStatus::check_failed);
    }
  }
  outcome.model_fault = model_fault_message("run", session);
  outcome.exit_status = exit_status_after_model(outcome.exit_status, session);
  outcome.exit_status = exit_status_after_scenario(outcome.exit_status, session);
  outcome.junit_xml = scenario_junit_xml(session, request.setup.vehicle, "hilemu run");
  return outcome;
}

}  // namespace hilemu::hil
