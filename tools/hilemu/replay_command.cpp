// hilemu replay: a recording or a plain candump log through a fresh session, in virtual time.
//
//   hilemu replay drive1/ --check               the recording's outputs again, byte for byte?
//   hilemu replay drive1/ --out replayed.log    the outputs of this build (e.g. a new model version)
//   hilemu replay car.log --out out.log --vehicle volvo_s90 --speed 50     a plain candump -l log
//
// Exit status: 0 done (and identical with --check), 1 --check found differences, 2 could not
// replay (bad usage, bad input: file:line:column messages on stderr).

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "common/error.hpp"
#include "can/frame_log_formats.hpp"
#include "emulator/parameter_loader.hpp"
#include "hil/data_directories.hpp"
#include "tools/hilemu/commands.hpp"
#include "hil/replay/output_comparison.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/replay.hpp"
#include "hil/replay/replay_input.hpp"
#include "hil/bus_interfaces.hpp"
#include "hil/session_setup.hpp"
#include "hil/summary.hpp"
#include "hil/replay/sha256.hpp"

namespace hilemu::hil {
namespace {

namespace fs = std::filesystem;

struct ReplayArguments {
  std::string source;
  std::string out;
  bool check = false;
  bool lenient = false;
  bool accept_invalid_frames = false;
  std::string vehicle;
  std::string dbc;
  std::string mapping;
  std::string model;
  std::optional<double> step;
  std::optional<double> speed_kmh;
  std::optional<double> friction;
  std::string steering_mode;
  std::optional<double> duration;
  std::vector<std::string> interfaces;  // --iface [BUS=]IFACE
  std::string summary_json;
  bool quiet = false;
};

// The file a recording names, if it still matches; an override with a warning; else a refusal.
std::string resolve_recorded_file(const std::string& what, const std::string& option, const RecordedFile& recorded,
                                  const std::string& override_path, const fs::path& config_file, bool is_preset) {
  if (!override_path.empty()) {
    fs::path path = override_path;
    if (is_preset) path = emulator::find_preset(override_path, hil::preset_directories());
    const std::string digest = sha256_file(path);
    if (digest != recorded.sha256) {
      std::cerr << fmt::format(
          "hilemu replay: warning: replaying with {} {} (sha256 {}) instead of the recorded {} "
          "(sha256 {}): differences from the recording are expected\n",
          what, path.string(), digest.substr(0, 12), recorded.path, recorded.sha256.substr(0, 12));
    }
    return override_path;
  }
  fs::path path = recorded.path;
  if (!fs::exists(path) && is_preset) path = emulator::find_preset(recorded.name, hil::preset_directories());
  if (!fs::exists(path)) {
    throw ReplayError(
        fmt::format("{}: error: the recorded {} {} does not exist here; give {} FILE (the file with "
                    "sha256 {})",
                    config_file.string(), what, recorded.path, option, recorded.sha256));
  }
  const std::string digest = sha256_file(path);
  if (digest != recorded.sha256) {
    throw ReplayError(
        fmt::format("{}: error: the {} {} has changed since the recording (sha256 {} recorded, {} now); "
                    "refusing to replay against it: restore it, or give {} {} to replay against the "
                    "new one anyway",
                    config_file.string(), what, path.string(), recorded.sha256, digest, option, path.string()));
  }
  return path.string();
}

void print_lines(const std::vector<std::string>& lines, const std::string& heading) {
  if (lines.empty()) return;
  std::cerr << heading << '\n';
  for (const std::string& line : lines) std::cerr << line << '\n';
}

int replay(const ReplayArguments& arguments) {
  if (arguments.out.empty() && !arguments.check) {
    throw UsageError("give --out FILE (or --out - for stdout) and/or, for a recording, --check");
  }
  const fs::path source = arguments.source;
  const bool recording = fs::is_directory(source);
  if (!recording && !fs::exists(source)) throw UsageError(source.string() + ": no such file or directory");
  ReplayReadOptions read_options;
  read_options.lenient = arguments.lenient;
  read_options.accept_invalid_frames = arguments.accept_invalid_frames;

  SetupOptions setup_options;
  std::optional<RecordingConfig> config;
  if (recording) {
    for (const auto& [given, name] : {std::pair{arguments.step.has_value(), "--step"},
                                      {arguments.speed_kmh.has_value(), "--speed"},
                                      {arguments.friction.has_value(), "--friction"},
                                      {!arguments.model.empty(), "--model"},
                                      {!arguments.steering_mode.empty(), "--steering-mode"},
                                      {arguments.duration.has_value(), "--duration"}}) {
      if (given)
        throw UsageError(
            std::string(name) +
            " applies to plain logs: a recording replays with the options it was recorded with (config.toml)");
    }
    const fs::path config_file = source / recording_config_file;
    config = read_config(config_file);
    if (!config->outcome) {
      std::cerr << fmt::format("hilemu replay: warning: {} has no [result]: the recording did not end cleanly\n",
                               config_file.string());
    } else if (config->outcome->dropped_ticks != 0 || config->outcome->dropped_frames != 0) {
      std::cerr << fmt::format("hilemu replay: warning: {}: the recorder dropped {} ticks ({} frames)\n",
                               config_file.string(), config->outcome->dropped_ticks, config->outcome->dropped_frames);
    }
    setup_options.dbc = resolve_recorded_file("DBC", "--dbc", config->dbc, arguments.dbc, config_file, false);
    setup_options.mapping =
        resolve_recorded_file("mapping", "--mapping", config->mapping, arguments.mapping, config_file, false);
    setup_options.vehicle =
        resolve_recorded_file("vehicle preset", "--vehicle", config->vehicle, arguments.vehicle, config_file, true);
    setup_options.step = config->step_s;
    setup_options.speed_kmh = config->speed_kmh;
    setup_options.friction = config->friction;
    setup_options.steering_mode = config->steering_mode;
    setup_options.model = config->model_option;
  } else {
    if (arguments.check) {
      throw UsageError("--check compares with a recording's output.log: " + source.string() +
                       " is a plain log (compare two --out files with cmp or diff)");
    }
    if (!arguments.vehicle.empty()) setup_options.vehicle = arguments.vehicle;
    setup_options.dbc = arguments.dbc;
    setup_options.mapping = arguments.mapping;
    setup_options.model = arguments.model;
    if (arguments.step) setup_options.step = *arguments.step;
    setup_options.speed_kmh = arguments.speed_kmh.value_or(0.0);
    setup_options.friction = arguments.friction;
    setup_options.steering_mode = arguments.steering_mode;
  }

  const Setup setup = load_setup(setup_options);
  if (!arguments.quiet) {
    for (const std::string& warning : setup.warnings) std::cerr << "hilemu replay: warning: " << warning << '\n';
  }
  std::unique_ptr<Session> session = setup.make_session();
  const std::int64_t step_ns = session->step().count();
  if (config && step_ns != config->step_ns) {
    throw ReplayError(fmt::format("{}: error: options.step_s = {} gives a step of {} ns, but options.step_ns = {}",
                                  (source / recording_config_file).string(), config->step_s, step_ns, config->step_ns));
  }
  if (!recording && arguments.duration) {
    if (*arguments.duration <= 0) throw UsageError("--duration must be positive");
    read_options.tick_count =
        static_cast<std::uint64_t>(std::llround(*arguments.duration * 1e9 / static_cast<double>(step_ns)));
  }

  if (!recording && setup.mapping->buses.size() > 1) {
    read_options.interfaces = resolve_interfaces(setup.mapping->buses, arguments.interfaces);
  }
  ReplayInput input = recording ? read_recording_input(source, *config, read_options)
                                : read_plain_log(source, *setup.database, step_ns, read_options);
  // The names the recording's output.log uses (for --check), and those of the output written.
  const std::vector<std::string> recorded_interfaces = input.interfaces;
  std::vector<std::string> output_interfaces = input.interfaces;
  if (!arguments.interfaces.empty()) {
    std::vector<BusMapping> buses = setup.mapping->buses;
    for (std::size_t channel = 0; channel < buses.size() && channel < input.interfaces.size(); ++channel) {
      buses[channel].interface = input.interfaces[channel];
    }
    output_interfaces = resolve_interfaces(buses, arguments.interfaces);
  }
  if (output_interfaces.empty() || output_interfaces.front().empty()) output_interfaces = {"can0"};
  print_lines(input.warnings, "hilemu replay: warnings:");

  const auto started = std::chrono::steady_clock::now();
  ReplayRun run = run_replay(*session, input);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const double simulated = static_cast<double>(input.last_tick + 1) * static_cast<double>(step_ns) * 1e-9;

  if (!arguments.out.empty()) {
    try {
      // candump -l unless the file's extension names another format of the frame-log seam.
      const can::FrameLogFormat* format = can::find_frame_log_format_by_extension(arguments.out);
      const auto writer = can::open_frame_log_writer(arguments.out, format != nullptr ? format->name : "candump");
      write_output_log(*writer, run.outputs, input.start, step_ns, output_interfaces);
      writer->close();
    } catch (const can::FrameLogError& error) {
      throw ReplayError(error.what());
    }
  }
  std::ostream& report = arguments.out == "-" ? std::cerr : std::cout;
  Summary summary("", "hilemu replay");
  summary.count("ticks", "ticks", run.ticks_run)
      .quantity("step_ms", "step", static_cast<double>(step_ns) * 1e-6, "ms")
      .quantity("simulated_s", "simulated", simulated, "s", 3)
      .quantity("elapsed_s", "wall clock", elapsed, "s", 3)
      .quantity("real_time_factor", "real-time factor", elapsed > 0 ? simulated / elapsed : 0.0, "", 0)
      .count("frames_applied", "frames applied", input.frames.size())
      .count("frames_sent", "sent", run.outputs.size());

  int status = exit_code(ExitStatus::success);
  if (arguments.check) {
    std::vector<std::string> skipped_outputs;
    std::vector<OutputRecord> recorded =
        read_output_log(source / recording_output_file, input.start, step_ns, input.finish_frames, recorded_interfaces,
                        arguments.lenient, skipped_outputs);
    for (std::string& line : skipped_outputs) input.skipped.push_back(std::move(line));
    if (!input.ended) {
      // A recording cut short: compare only the ticks every file has in full.
      std::uint64_t until = input.last_tick;
      if (!recorded.empty()) until = std::min(until, recorded.back().tick);
      const auto before = [until](const OutputRecord& record) { return record.tick >= until; };
      std::erase_if(recorded, before);
      std::erase_if(run.outputs, before);
      std::cerr << fmt::format("hilemu replay: the recording has no END: comparing ticks 0 to {} only\n",
                               until == 0 ? 0 : until - 1);
    }
    const OutputComparison comparison = compare_outputs(recorded, run.outputs);
    if (comparison.first) {
      report << describe(*comparison.first, *setup.database, (source / recording_output_file).string(), step_ns);
    }
    summary.section("check", "check")
        .count("compared", "frames compared", comparison.compared)
        .count("differing", "differing", comparison.differing)
        .count("missing", "missing", comparison.missing)
        .count("extra", "extra", comparison.extra)
        .verdict("verdict", comparison.identical() ? "identical to the recording" : "DIFFERENT from the recording");
    if (!comparison.identical()) status = exit_code(ExitStatus::check_failed);
  }
  report << summary.render_text() << std::flush;
  if (!arguments.summary_json.empty()) {
    std::ofstream file(arguments.summary_json);
    file << summary.render_json();
    if (!file.flush()) throw Error(arguments.summary_json + ": cannot write the summary");
  }
  if (!input.skipped.empty()) {
    print_lines(input.skipped, "hilemu replay: --lenient: lines left out:");
    std::cerr << fmt::format("hilemu replay: {} line{} left out (--lenient)\n", input.skipped.size(),
                             input.skipped.size() == 1 ? "" : "s");
  }
  return status;
}

}  // namespace

void add_replay_command(CLI::App& app) {
  auto arguments = std::make_shared<ReplayArguments>();
  auto* command = app.add_subcommand(
      "replay", "re-run a recording (hilemu run --record DIR) or a plain candump -l log in virtual time");
  command->add_option("source", arguments->source, "a recording directory, or a candump -l log of input frames")
      ->required();
  command->add_option("--out", arguments->out,
                      "write the output frames here (candump -l, like output.log; - = stdout)");
  command->add_flag("--check", arguments->check,
                    "compare with the recording's output.log: first difference and a summary; exit 1 if any");
  command->add_flag("--lenient", arguments->lenient,
                    "skip bad lines (each reported with file:line, and counted) instead of stopping at the first");
  command->add_flag("--accept-invalid-frames", arguments->accept_invalid_frames,
                    "plain logs: feed ids the DBC lacks and wrong lengths to the session (which counts them) "
                    "instead of refusing them");
  command->add_option("--vehicle", arguments->vehicle,
                      "preset name or TOML file (recording: override, with a warning)");
  command->add_option("--dbc", arguments->dbc, "DBC database (recording: override, with a warning)");
  command->add_option("--mapping", arguments->mapping, "signal mapping TOML (recording: override, with a warning)");
  command->add_option("--model", arguments->model, "plain logs: two_track or bicycle (default: the preset's)");
  command->add_option("--step", arguments->step, "plain logs: fixed step in s (default 0.001)");
  command->add_option("--speed", arguments->speed_kmh, "plain logs: initial speed in km/h (default 0)");
  command->add_option("--friction", arguments->friction, "plain logs: road friction coefficient, all wheels");
  command->add_option("--steering-mode", arguments->steering_mode, "plain logs: wheel_angle or driver_torque");
  command->add_option("--duration", arguments->duration,
                      "plain logs: run this many seconds (default: up to the tick of the last frame)");
  command->add_option("--iface", arguments->interfaces,
                      "interface of a bus, as BUS=IFACE (repeatable), or IFACE for a one-bus mapping: plain logs of "
                      "several buses route each line to the bus with its interface; the output lines name it "
                      "(default: the recording's, the mapping's, or a one-bus log's first)");
  command->add_option("--summary-json", arguments->summary_json,
                      "write the summary (and the --check verdict) as JSON to this file");
  command->add_flag("--quiet", arguments->quiet, "do not print the DBC and mapping warnings");
  command->callback([arguments] { command_exit_status() = replay(*arguments); });
}

}  // namespace hilemu::hil
