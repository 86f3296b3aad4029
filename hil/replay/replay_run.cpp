#include "hil/replay/replay_run.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string_view>
#include <tuple>

#include <fmt/format.h>

#include "can/frame_log_formats.hpp"
#include "common/error.hpp"
#include "common/regular_file.hpp"
#include "common/replacing_file.hpp"
#include "emulator/parameter_loader.hpp"
#include "emulator/road_loader.hpp"
#include "hil/bus_interfaces.hpp"
#include "hil/data_directories.hpp"
#include "hil/faults/fault_report.hpp"
#include "hil/model_fault_report.hpp"
#include "hil/scenario_report.hpp"
#include "hil/replay/output_comparison.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/replay.hpp"
#include "hil/replay/replay_input.hpp"
#include "hil/replay/sha256.hpp"
#include "hil/session_setup.hpp"

namespace hilemu::hil {
namespace {

namespace fs = std::filesystem;

// A set-up file of the replay, read once (a regular file within max_setup_file_bytes), with what it
// was recorded as.
struct ReplayFile {
  SetupFile file;
  std::string digest;    // sha256 of file.bytes
  bool changed = false;  // the recorded file (no override) whose digest is not the recorded one
};

// Where a recorded file may also be found by its name: the DBC and mapping nowhere (their path
// only), a preset or a road in the data directories.
enum class NamedIn { nowhere, presets, roads };

std::string_view kind_of(NamedIn where) { return where == NamedIn::presets ? "preset" : "road"; }

fs::path find_named(NamedIn where, const std::string& name) {
  return where == NamedIn::presets ? emulator::find_preset(name, hil::preset_directories())
                                   : emulator::find_road(name, hil::road_directories());
}

// The file a recording names (relative paths against the recording's directory; a preset or road
// by name only in the data directories), or the override given on the command line (with a warning
// when it is not the recorded file). The refusal of a changed recorded file waits until it is known
// whether the file loads at all (run_replay_request).
ReplayFile resolve_recorded_file(const std::string& what, const std::string& table, const std::string& option,
                                 const RecordedFile& recorded, const std::string& override_path,
                                 const fs::path& config_file, NamedIn named_in, std::vector<std::string>& warnings) {
  const bool found_by_name = named_in != NamedIn::nowhere;
  // `prefix`: where the name came from ("config.toml:12:8: error: ", "--dbc: ").
  const auto read = [&](const fs::path& path, const std::string& prefix) {
    try {
      ReplayFile replay_file{read_setup_file(path), {}, false};
      replay_file.digest = sha256_hex(replay_file.file.bytes);
      return replay_file;
    } catch (const FileReadError& error) {
      throw ReplayError(fmt::format("{}{} {} {}", prefix, what, path.string(), error.reason()));
    }
  };
  if (!override_path.empty()) {
    fs::path path = override_path;
    if (found_by_name) path = find_named(named_in, override_path);
    ReplayFile given = read(path, option + ": ");
    if (given.digest != recorded.sha256) {
      warnings.push_back(
          fmt::format("hilemu replay: warning: replaying with {} {} (sha256 {}) instead of the recorded {} "
                      "(sha256 {}): differences from the recording are expected",
                      what, path.string(), given.digest.substr(0, 12), recorded.path, recorded.sha256.substr(0, 12)));
    }
    return given;
  }
  const std::string path_at = located(config_file, recorded.path_at);
  fs::path path = recorded.path;
  if (path.is_relative()) path = config_file.parent_path() / path;
  std::error_code error;
  if (!fs::exists(path, error) && found_by_name) {
    const std::string name_at = located(config_file, recorded.name_at);
    if (const std::string problem = preset_name_problem(recorded.name); !problem.empty()) {
      throw ReplayError(
          fmt::format("{}: error: {}.name '{}' is not a {} name ({}), and {}.path {} does not "
                      "exist here: a recording's {} is looked up by name only in the data "
                      "directories; give {} FILE (the file with sha256 {})",
                      name_at, table, recorded.name, kind_of(named_in), problem, table, recorded.path,
                      kind_of(named_in), option, recorded.sha256));
    }
    try {
      path = find_named(named_in, recorded.name);
    } catch (const Error&) {
      throw ReplayError(
          fmt::format("{}: error: the recorded {} {} does not exist here, nor a {} named '{}' "
                      "in the data directories; give {} FILE (the file with sha256 {})",
                      name_at, what, recorded.path, kind_of(named_in), recorded.name, option, recorded.sha256));
    }
  }
  if (!fs::exists(path, error)) {
    throw ReplayError(
        fmt::format("{}: error: the recorded {} {} does not exist here; give {} FILE (the file with "
                    "sha256 {})",
                    path_at, what, path.string(), option, recorded.sha256));
  }
  ReplayFile replay_file = read(path, path_at + ": error: " + table + ".path: ");
  replay_file.changed = replay_file.digest != recorded.sha256;
  return replay_file;
}

// The refusal of a recorded file that is no longer the one recorded (it loads: its digest is that of
// a DBC, mapping or preset, no secret).
[[noreturn]] void refuse_changed(const std::string& what, const std::string& option, const RecordedFile& recorded,
                                 const ReplayFile& now, const fs::path& config_file) {
  const std::string path = now.file.path.string();
  throw ReplayError(
      fmt::format("{}: error: the {} {} has changed since the recording (sha256 {} recorded, {} now); "
                  "refusing to replay against it: restore it, or give {} {} to replay against the "
                  "new one anyway",
                  config_file.string(), what, path, recorded.sha256, now.digest, option, path));
}

// The .tir file the replayed preset loaded against the recorded one: the preset's digest does not cover
// the file it names. Refused when it changed, unless the user chose another preset (--vehicle).
void check_tire_file(const RecordedFile& recorded, const Setup& setup, bool vehicle_overridden,
                     const fs::path& config_file, std::vector<std::string>& warnings) {
  const emulator::TireParameters& tires = setup.parameters.tires;
  if (!tires.tir_text) return;  // another preset (--vehicle), without a .tir: its own warning says so
  const std::string digest = sha256_hex(*tires.tir_text);
  if (digest == recorded.sha256) return;
  if (vehicle_overridden) {
    warnings.push_back(fmt::format(
        "hilemu replay: warning: replaying with the tire file {} (sha256 {}) instead of the recorded {} (sha256 {}): "
        "differences from the recording are expected",
        tires.tir_file, digest.substr(0, 12), recorded.path, recorded.sha256.substr(0, 12)));
    return;
  }
  throw ReplayError(fmt::format(
      "{}: error: the tire file {} (the preset's tires.tir_file) has changed since the recording (sha256 {} recorded, "
      "{} now); refusing to replay against it: restore it, or give --vehicle {} to replay against the new one anyway",
      config_file.string(), tires.tir_file, recorded.sha256, digest, setup.vehicle_path.string()));
}

// Refuses an --out that is, or resolves (through links or `..`) to, one of `files`: replaying would
// destroy it (a recording's output.log is the reference --check compares with).
void refuse_out_onto(const fs::path& out, std::string_view what, const std::vector<fs::path>& files) {
  if (out.empty() || out == "-") return;
  std::error_code error;  // a path that cannot be resolved is compared by fs::equivalent only
  const fs::path resolved_out = fs::weakly_canonical(fs::absolute(out, error), error);
  for (const fs::path& file : files) {
    std::error_code file_error;
    const bool same =
        fs::equivalent(out, file, file_error) ||
        (!resolved_out.empty() && resolved_out == fs::weakly_canonical(fs::absolute(file, file_error), file_error));
    if (same) {
      throw UsageError(fmt::format("--out {} is {}, {} being replayed: it would be overwritten; write it elsewhere",
                                   out.string(), file.string(), what));
    }
  }
}

}  // namespace

ReplayOutcome run_replay_request(const ReplayRequest& request) {
  ReplayOutcome outcome;
  if (request.out.empty() && !request.check) {
    throw UsageError("give --out FILE (or --out - for stdout) and/or, for a recording, --check");
  }
  const fs::path source = request.source;
  const bool recording = fs::is_directory(source);
  if (!recording && !fs::exists(source)) throw UsageError(source.string() + ": no such file or directory");
  if (recording) {
    std::vector<fs::path> files;
    for (const std::string_view name : recording_file_names) files.push_back(source / name);
    refuse_out_onto(request.out, "a file of the recording", files);
  } else {
    refuse_out_onto(request.out, "the log", {source});
  }
  ReplayReadOptions read_options;
  read_options.lenient = request.lenient;
  read_options.accept_invalid_frames = request.accept_invalid_frames;
  if (request.reorder_window) {
    const double window = *request.reorder_window;
    if (!(window >= 0.0 && window <= max_reorder_window_seconds)) {
      throw UsageError(
          fmt::format("--reorder-window: {} s is not within 0 .. {} s", window, max_reorder_window_seconds));
    }
    read_options.reorder_window = std::chrono::nanoseconds(std::llround(window * 1e9));
  }

  SetupOptions setup_options;
  SetupFiles files;
  std::optional<RecordingConfig> config;
  if (recording) {
    for (const auto& [given, name] : {std::pair{request.step.has_value(), "--step"},
                                      {request.speed_kmh.has_value(), "--speed"},
                                      {request.friction.has_value(), "--friction"},
                                      {!request.model.empty(), "--model"},
                                      {!request.steering_mode.empty(), "--steering-mode"},
                                      {request.duration.has_value(), "--duration"},
                                      {request.reorder_window.has_value(), "--reorder-window"}}) {
      if (given)
        throw UsageError(
            std::string(name) +
            " applies to plain logs: a recording replays with the options it was recorded with (config.toml)");
    }
    const fs::path config_file = source / recording_config_file;
    config = read_config(config_file);
    // The logs are streamed by name: a FIFO or /dev/zero in their place would never end.
    const RecordingLogs& logs = recording_logs(*config);
    for (const std::string_view name : {recording_ticks_file, logs.input, logs.output}) {
      if (name == logs.output && !request.check) continue;
      try {
        require_regular_file(source / name);
      } catch (const FileReadError& error) {
        if (error.reason() != "no such file")
          throw ReplayError((source / name).string() + ": error: " + error.reason());
      }
    }
    if (!config->outcome) {
      outcome.warnings.push_back(fmt::format(
          "hilemu replay: warning: {} has no [result]: the recording did not end cleanly", config_file.string()));
    } else if (config->outcome->dropped_ticks != 0 || config->outcome->dropped_frames != 0) {
      outcome.warnings.push_back(fmt::format("hilemu replay: warning: {}: the recorder dropped {} ticks ({} frames)",
                                             config_file.string(), config->outcome->dropped_ticks,
                                             config->outcome->dropped_frames));
    }
    const ReplayFile dbc = resolve_recorded_file("DBC", "dbc", "--dbc", config->dbc, request.dbc, config_file,
                                                 NamedIn::nowhere, outcome.warnings);
    const ReplayFile mapping = resolve_recorded_file("mapping", "mapping", "--mapping", config->mapping,
                                                     request.mapping, config_file, NamedIn::nowhere, outcome.warnings);
    const ReplayFile vehicle = resolve_recorded_file("vehicle preset", "vehicle", "--vehicle", config->vehicle,
                                                     request.vehicle, config_file, NamedIn::presets, outcome.warnings);
    if (!config->road && !request.road.empty()) {
      throw UsageError(
          "--road: the recording was made without a road (config.toml has no [road]); replaying on one "
          "would be another run");
    }
    std::optional<ReplayFile> road;
    if (config->road) {
      road = resolve_recorded_file("road", "road", "--road", *config->road, request.road, config_file, NamedIn::roads,
                                   outcome.warnings);
      setup_options.road = road->file.path.string();
    }
    // The fault schedule the recording keeps (faults.toml in the directory), or --faults: another
    // schedule (a warning; with --check, differences are expected).
    std::optional<ReplayFile> faults;
    if (config->faults) {
      faults = resolve_recorded_file("fault schedule", "faults", "--faults", *config->faults, request.faults,
                                     config_file, NamedIn::nowhere, outcome.warnings);
    } else if (!request.faults.empty()) {
      faults = ReplayFile{read_setup_file(request.faults), {}, false};
      outcome.warnings.push_back(fmt::format(
          "hilemu replay: warning: the recording was made without faults; replaying with --faults {}: differences "
          "from the recording are expected",
          request.faults));
    }
    if (faults) setup_options.faults = faults->file.path.string();
    setup_options.dbc = dbc.file.path.string();
    setup_options.mapping = mapping.file.path.string();
    setup_options.vehicle = vehicle.file.path.string();
    files = SetupFiles{dbc.file, mapping.file, vehicle.file, road ? std::optional(road->file) : std::nullopt,
                       faults ? std::optional(faults->file) : std::nullopt};
    setup_options.step = config->step_s;
    setup_options.speed_kmh = config->speed_kmh;
    setup_options.friction = config->friction;
    setup_options.steering_mode = config->steering_mode;
    setup_options.scenario = config->scenario;
    setup_options.scenario_options = config->scenario_options;
    if (!config->scenario.empty()) setup_options.scenario_driver = config->scenario_driver;
    setup_options.driver_override = config->driver_override;
    setup_options.between_runs = config->between_runs_s;
    setup_options.model = config->model_option;
    const bool road_changed = road && road->changed;
    const bool faults_changed = faults && faults->changed;
    if (dbc.changed || mapping.changed || vehicle.changed || road_changed || faults_changed) {
      // A changed file that does not load is reported by its load error, without its digest: a
      // recording naming /etc/shadow must not print a digest of it. One that loads is refused here.
      load_setup(setup_options, files);
      if (dbc.changed) refuse_changed("DBC", "--dbc", config->dbc, dbc, config_file);
      if (mapping.changed) refuse_changed("mapping", "--mapping", config->mapping, mapping, config_file);
      if (vehicle.changed) refuse_changed("vehicle preset", "--vehicle", config->vehicle, vehicle, config_file);
      if (road_changed) refuse_changed("road", "--road", *config->road, *road, config_file);
      refuse_changed("fault schedule", "--faults", *config->faults, *faults, config_file);
    }
  } else {
    if (request.check) {
      throw UsageError("--check compares with a recording's output.log: " + source.string() +
                       " is a plain log (compare two --out files with cmp or diff)");
    }
    if (!request.vehicle.empty()) setup_options.vehicle = request.vehicle;
    setup_options.dbc = request.dbc;
    setup_options.mapping = request.mapping;
    setup_options.model = request.model;
    if (request.step) setup_options.step = *request.step;
    setup_options.speed_kmh = request.speed_kmh.value_or(0.0);
    setup_options.friction = request.friction;
    setup_options.steering_mode = request.steering_mode;
    setup_options.road = request.road;
    setup_options.faults = request.faults;
  }

  const Setup setup = load_setup(setup_options, files);
  if (config && config->tire_file) {
    check_tire_file(*config->tire_file, setup, !request.vehicle.empty(), source / recording_config_file,
                    outcome.warnings);
  }
  if (!request.quiet) {
    for (const std::string& warning : setup.warnings) outcome.warnings.push_back("hilemu replay: warning: " + warning);
  }
  std::unique_ptr<Session> session = setup.make_session();
  const std::int64_t step_ns = session->step().count();
  if (config && step_ns != config->step_ns) {
    throw ReplayError(fmt::format("{}: error: options.step_s = {} gives a step of {} ns, but options.step_ns = {}",
                                  (source / recording_config_file).string(), config->step_s, step_ns, config->step_ns));
  }
  if (request.max_duration) read_options.max_ticks = max_ticks_of_seconds(*request.max_duration, step_ns);
  if (!recording && request.duration) {
    if (*request.duration <= 0) throw UsageError("--duration must be positive");
    read_options.tick_count =
        static_cast<std::uint64_t>(std::llround(*request.duration * 1e9 / static_cast<double>(step_ns)));
  }

  if (!recording && setup.mapping->buses.size() > 1) {
    read_options.interfaces = resolve_interfaces(setup.mapping->buses, request.interfaces);
  }
  ReplayInput input = recording ? read_recording_input(source, *config, read_options)
                                : read_plain_log(source, *setup.database, step_ns, read_options);
  // The live control commands (docs/control.md), applied at their ticks as live; none in a plain log
  // or a recording made before control.log existed.
  std::optional<ControlLog> commands;
  if (recording && fs::exists(source / recording_control_file)) {
    try {
      require_regular_file(source / recording_control_file);
    } catch (const FileReadError& error) {
      throw ReplayError((source / recording_control_file).string() + ": error: " + error.reason());
    }
    commands.emplace(source / recording_control_file, setup);
  }
  // The names the recording's output.log uses (for --check), and those of the output written.
  const std::vector<std::string> recorded_interfaces = input.interfaces;
  std::vector<std::string> output_interfaces = input.interfaces;
  if (!request.interfaces.empty()) {
    std::vector<BusMapping> buses = setup.mapping->buses;
    for (std::size_t channel = 0; channel < buses.size() && channel < input.interfaces.size(); ++channel) {
      buses[channel].interface = input.interfaces[channel];
    }
    output_interfaces = resolve_interfaces(buses, request.interfaces);
  }
  if (output_interfaces.empty() || output_interfaces.front().empty()) output_interfaces = {"can0"};
  if (!input.warnings.empty()) outcome.warnings.push_back("hilemu replay: warnings:");
  for (const std::string& warning : input.warnings) outcome.warnings.push_back(warning);

  // The outputs go to the output log and to the comparison as they are sent, none kept: memory
  // follows the input, not the simulated span, with --check too (the reference is read alongside).
  // candump -l unless the file's extension names another format of the frame-log seam. A file is
  // replaced only by a whole replay: one that stops (an input that changed under it) leaves none.
  std::optional<ReplacingFile> output_file;
  const auto open_output = [&request, &output_file] {
    const can::FrameLogFormat* format = can::find_frame_log_format_by_extension(request.out);
    const std::string_view name = format != nullptr ? format->name : "candump";
    if (request.out == "-") return can::open_frame_log_writer(request.out, name);
    output_file.emplace(request.out);
    return can::open_frame_log_writer(output_file->stream(), request.out, name);
  };
  SkippedLines skipped_outputs;
  std::optional<OutputLogReader> reference;
  std::optional<OutputComparer> comparer;
  std::optional<OutputRecord> next_recorded;
  std::tuple<bool, std::uint64_t> recorded_ahead_group;
  if (request.check) {
    reference.emplace(source / recording_logs(*config).output, input.start, step_ns, input.finish_frames,
                      recorded_interfaces, request.lenient, skipped_outputs);
    comparer.emplace(input.ended);
    next_recorded = reference->next();
  }
  // The recorded side is read up to the group (tick, or finish()) the replay has reached, and one
  // record beyond it: that one tells the comparer the groups before it are complete.
  const auto group_of = [](const OutputRecord& record) { return std::make_tuple(record.final, record.tick); };
  bool recorded_ahead = false;
  const auto read_recorded_up_to = [&](const OutputRecord* replayed) {
    if (recorded_ahead && replayed != nullptr && group_of(*replayed) < recorded_ahead_group) return;
    recorded_ahead = false;
    while (next_recorded) {
      const bool beyond = replayed != nullptr && group_of(*next_recorded) > group_of(*replayed);
      comparer->add_recorded(*next_recorded);
      if (beyond) recorded_ahead_group = group_of(*next_recorded);
      next_recorded = reference->next();
      if (beyond) {
        recorded_ahead = true;
        return;
      }
    }
    comparer->recorded_ended();
  };
  const auto started = std::chrono::steady_clock::now();
  ReplayRun run;
  try {
    std::unique_ptr<can::FrameLogWriter> writer;
    if (!request.out.empty()) writer = open_output();
    run = run_replay(
        *session, input,
        [&](const OutputRecord& output) {
          if (writer) write_output_record(*writer, output, input.start, step_ns, output_interfaces);
          if (comparer) {
            comparer->add_replayed(output);
            read_recorded_up_to(&output);
          }
        },
        commands ? &*commands : nullptr);
    if (comparer) read_recorded_up_to(nullptr);
    if (writer) writer->close();
    if (output_file) output_file->commit();
  } catch (const can::FrameLogError& error) {
    throw ReplayError(error.what());
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const double simulated = static_cast<double>(input.last_tick + 1) * static_cast<double>(step_ns) * 1e-9;

  Summary& summary = outcome.summary;
  summary.count("ticks", "ticks", run.ticks_run)
      .quantity("step_ms", "step", static_cast<double>(step_ns) * 1e-6, "ms")
      .quantity("simulated_s", "simulated", simulated, "s", 3)
      .quantity("elapsed_s", "wall clock", elapsed, "s", 3)
      .quantity("real_time_factor", "real-time factor", elapsed > 0 ? simulated / elapsed : 0.0, "", 0)
      .count("frames_received", "frames received", input.frame_count)
      .count("frames_sent", "sent", run.frames_sent);
  add_model_section(summary, *session);
  add_scenario_section(summary, *session);
  faults::add_fault_section(summary, *session);
  if (commands && commands->size() > 0) {
    SummarySection& control = summary.section("control", "control commands (control.log)")
                                  .count("commands", "applied", run.commands_applied)
                                  .count("markers", "markers", run.marker_count);
    for (std::size_t index = 0; index < run.markers.size(); ++index) {
      control.text(fmt::format("marker_{}", index + 1), "marker", run.markers[index]);
    }
    if (run.marker_count > run.markers.size()) {
      control.count("markers_not_listed", "more markers not listed", run.marker_count - run.markers.size());
    }
    for (const std::string& failure : run.command_failures) {
      outcome.warnings.push_back("hilemu replay: warning: " + failure);
    }
    // A command stamped after the recording's last tick was never applied live either (the run had
    // ended): an edit, or a recording cut short.
    if (const std::uint64_t left = commands->size() - commands->taken(); left > 0) {
      outcome.warnings.push_back(fmt::format(
          "hilemu replay: warning: {}: {} command{} after the recording's last tick (the last at tick {}) not applied",
          recording_control_file, left, left == 1 ? "" : "s", commands->last_tick()));
    }
  }

  if (request.check) {
    input.skipped.add(std::move(skipped_outputs));
    const OutputComparison comparison = comparer->finish(input.last_tick);
    if (!input.ended) {
      const std::uint64_t until = comparer->compared_until();
      outcome.warnings.push_back(fmt::format("hilemu replay: the recording has no END: comparing ticks 0 to {} only",
                                             until == 0 ? 0 : until - 1));
    }
    if (comparison.first) {
      outcome.difference =
          describe(*comparison.first, *setup.database, (source / recording_logs(*config).output).string(), step_ns);
    }
    summary.section("check", "check")
        .count("compared", "frames compared", comparison.compared)
        .count("differing", "differing", comparison.differing)
        .count("missing", "missing", comparison.missing)
        .count("extra", "extra", comparison.extra)
        .verdict("verdict", comparison.identical() ? "identical to the recording" : "DIFFERENT from the recording");
    if (!comparison.identical()) outcome.exit_status = exit_code(ExitStatus::check_failed);
  }
  if (const std::string fault = model_fault_message("replay", *session); !fault.empty()) {
    outcome.warnings.push_back(fault);
  }
  outcome.exit_status = exit_status_after_model(outcome.exit_status, *session);
  outcome.exit_status = exit_status_after_scenario(outcome.exit_status, *session);
  outcome.skipped = std::move(input.skipped);
  return outcome;
}

}  // namespace hilemu::hil
