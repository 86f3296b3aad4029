// hilemu scenario: runs an offline manoeuvre (emulator/manoeuvres) on a preset in simulated time and
// writes the time series as CSV and the metrics as JSON.
//
//   hilemu scenario --list                        the scenarios
//   hilemu scenario step_steer --list             that scenario's options and defaults
//   hilemu scenario step_steer --vehicle semar_t --speed 50 --out run.csv [--summary run.json]
//   hilemu scenario braking_100_0 --vehicle semar_t --road split_mu --out run.csv   (any scenario, any road)
//   hilemu scenario inputs --file drive.csv --vehicle semar_t --out run.csv  (driven by measured inputs)
//   hilemu scenario inputs --file drive.log [--dbc D --mapping M] --vehicle semar_t --out run.csv

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <memory>
#include <set>
#include <tuple>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "common/error.hpp"
#include "emulator/manoeuvres/inputs_run.hpp"
#include "emulator/manoeuvres/scenarios.hpp"
#include "emulator/parameter_loader.hpp"
#include "emulator/road_loader.hpp"
#include "emulator/tires/tire_registry.hpp"
#include "hil/data_directories.hpp"
#include "hil/junit_report.hpp"
#include "tools/hilemu/commands.hpp"
#include "hil/model_inputs.hpp"
#include "hil/name_suggestions.hpp"
#include "hil/replay/input_csv.hpp"
#include "hil/replay/input_log.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/replay_input.hpp"
#include "hil/replay/sha256.hpp"
#include "hil/session_setup.hpp"
#include "tools/hilemu/scenario_output.hpp"

namespace hilemu::hil {

namespace {

namespace manoeuvres = emulator::manoeuvres;

struct ScenarioArguments {
  std::string name;
  bool list = false;
  std::string vehicle;
  std::string out;
  std::string summary;
  std::string junit;  // --junit FILE
  std::string road;
  long long every = 10;
  double step = emulator::default_step_size;
  std::string tire;
  std::string model;
  std::string driver = "seed001";
  bool no_feedforward = false;
  double kp = std::numeric_limits<double>::quiet_NaN();
  double ki = std::numeric_limits<double>::quiet_NaN();
  double kd = std::numeric_limits<double>::quiet_NaN();
  // scenario inputs: the time series, how to decode a CAN log, what to write besides the run
  std::string file;
  std::string dbc;
  std::string mapping;
  std::string steering_mode;
  std::string write_inputs;
  std::optional<double> max_duration;    // --max-duration S: the longest drive (simulated s)
  std::string signals;                   // --signals LIST: the output columns of the CSV ("" = every signal)
  std::map<std::string, double> values;  // scenario options, by name
  std::map<std::string, CLI::Option*> options;
};

std::vector<std::string> scenario_names() {
  std::vector<std::string> names;
  for (const auto& definition : manoeuvres::scenario_catalogue()) names.push_back(definition.name);
  return names;
}

std::string format_default(const manoeuvres::OptionSpec& spec) {
  return std::isnan(spec.default_value) ? std::string{"-"} : fmt::format("{:g}", spec.default_value);
}

// `hilemu scenario inputs`: not a catalogue manoeuvre (it is driven by a file, not by options), but
// described the same way for --list and the JSON summary.
const manoeuvres::ScenarioDefinition& inputs_definition() {
  static const manoeuvres::ScenarioDefinition definition{
      "inputs",
      "drive the model with a time series of inputs: --file drive.csv, or a CAN log through the DBC and mapping",
      "docs/manoeuvres.md (inputs): measured steering, pedals, pressures, gear, friction, ESC and EPS requests",
      {{"speed", "km/h", 0.0, "initial speed"}, {"mu", "-", 1.0, "friction of all wheels where the inputs give none"}},
      nullptr,
      nullptr};
  return definition;
}

void print_catalogue() {
  std::cout << "Scenarios (hilemu scenario NAME --list shows the options of one):\n";
  for (const auto& definition : manoeuvres::scenario_catalogue()) {
    std::cout << fmt::format("  {:<22} {}\n  {:<22} [{}]\n", definition.name, definition.title, "",
                             definition.reference);
  }
  const auto& inputs = inputs_definition();
  std::cout << fmt::format("  {:<22} {}\n  {:<22} [{}]\n", inputs.name, inputs.title, "", inputs.reference);
}

void print_scenario(const manoeuvres::ScenarioDefinition& definition) {
  std::cout << definition.name << ": " << definition.title << "\n  reference: " << definition.reference
            << "\n  options:\n";
  for (const auto& spec : definition.options) {
    std::cout << fmt::format("    --{:<22} {:>8} {:<8} {}\n", spec.name, format_default(spec), spec.unit, spec.help);
  }
  if (&definition != &inputs_definition()) return;
  std::cout << "    --file FILE  --dbc FILE  --mapping FILE  --steering-mode MODE  --write-inputs FILE  "
               "--signals LIST\n  CSV columns (time[s] first; any unit of the column's dimension):\n";
  for (const ModelInput& input : model_inputs()) {
    std::string unit = input.kind == InputKind::number ? "[" + std::string{input.unit} + "]" : std::string{};
    if (input.kind == InputKind::choice) {
      for (std::size_t i = 0; i < input.choices.size(); ++i) unit += (i ? "|" : " ") + std::string{input.choices[i]};
    } else if (input.kind == InputKind::flag) {
      unit = " 0|1";
    }
    std::cout << fmt::format("    {:<40} {}\n", std::string{input.name} + unit, input.description);
  }
}

emulator::TireModelKind tire_kind(const std::string& name) {
  if (const auto kind = emulator::find_tire_model(name)) return *kind;
  const std::span<const std::string_view> names = emulator::tire_model_names();
  throw UsageError("--tire: unknown tire model '" + name + "'" +
                   did_you_mean(name, std::vector<std::string>(names.begin(), names.end())) + "; choose " +
                   emulator::tire_model_choices());
}

emulator::ModelKind model_kind(const std::string& name) {
  if (name == "two_track") return emulator::ModelKind::two_track;
  if (name == "bicycle") return emulator::ModelKind::bicycle;
  throw UsageError("--model: unknown model '" + name + "'" + did_you_mean(name, {"two_track", "bicycle"}) +
                   "; choose two_track or bicycle");
}

manoeuvres::SpeedControllerSettings driver_settings(const std::string& name) {
  if (name == "seed001") return manoeuvres::SpeedControllerSettings::seed001();
  if (name == "seed002") return manoeuvres::SpeedControllerSettings::seed002();
  throw UsageError("--driver: unknown speed controller '" + name + "'" + did_you_mean(name, {"seed001", "seed002"}) +
                   "; choose seed001 (Kp 150, Ki 20, Kd 5, wheel torque) or seed002 (Kp 200, Ki 20, Kd 10, percent)");
}

std::filesystem::path default_summary_path(const std::filesystem::path& csv) {
  std::filesystem::path summary = csv;
  if (summary.extension() == ".csv") return summary.replace_extension(".json");
  return summary += ".json";
}

// The table as aligned text on stdout: label, columns, remark.
void print_table(const manoeuvres::SummaryTable& table) {
  std::cout << table.name << ":\n";
  std::string header = fmt::format("  {:<12}", "run");
  for (const std::string& column : table.columns) header += fmt::format(" {:>12}", column.substr(0, column.find('[')));
  std::cout << header << "\n";
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    std::string line = fmt::format("  {:<12}", r < table.labels.size() ? table.labels[r] : std::to_string(r + 1));
    for (double value : table.rows[r]) line += fmt::format(" {:>12.4g}", value);
    if (r < table.remarks.size()) line += "  " + table.remarks[r];
    std::cout << line << "\n";
  }
}

// --junit FILE: the verdict as JUnit XML (hil/junit_report.hpp); nothing without --junit.
void write_junit(const ScenarioArguments& arguments, const manoeuvres::ScenarioDefinition& definition,
                 const emulator::VehicleParameters& parameters, const manoeuvres::Summary& summary) {
  if (arguments.junit.empty()) return;
  std::ofstream file(arguments.junit);
  file << junit_xml({definition.name, parameters.name, "hilemu scenario", {}}, summary);
  if (!file.flush()) throw Error(arguments.junit + ": cannot write the JUnit report");
}

// A series scenario (fmvss126): --out is a directory that receives one CSV per run (its output columns:
// --signals), each summary table as CSV and summary.json (or --summary); exit 1 when the verdict is
// negative.
int run_series(const manoeuvres::ScenarioDefinition& definition, const emulator::VehicleParameters& parameters,
               const manoeuvres::RunSettings& settings, const manoeuvres::OptionValues& given,
               const ScenarioArguments& arguments, const RoadDescription& road,
               const std::vector<std::string>& signals) {
  const std::filesystem::path directory = arguments.out;
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error || !std::filesystem::is_directory(directory)) {
    throw UsageError("--out " + directory.string() + ": scenario " + definition.name +
                     " writes a directory of CSV files and cannot create it" +
                     (error ? ": " + error.message() : std::string{}));
  }
  const std::filesystem::path summary =
      arguments.summary.empty() ? directory / "summary.json" : std::filesystem::path{arguments.summary};
  const auto started = std::chrono::steady_clock::now();
  CsvSeriesWriter writer{directory, arguments.every, signals};
  manoeuvres::ScenarioResult result =
      manoeuvres::run_scenario(definition, parameters, settings, given, nullptr, &writer);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  for (const auto& table : result.summary.tables) write_table_csv(directory / (table.name + ".csv"), table);

  RunDescription description;
  description.definition = &definition;
  description.parameters = &parameters;
  description.settings = &settings;
  description.driver_name = arguments.driver;
  description.csv_files = writer.files();
  description.csv_every = arguments.every;
  description.road = road;
  write_json(summary, summary_json(description, result));

  for (const auto& metric : result.summary.metrics) {
    std::cout << fmt::format("{:<32} {:>10.4g} {:<12} {}\n", metric.name, metric.value, metric.unit,
                             metric.description);
  }
  for (const auto& table : result.summary.tables) print_table(table);
  std::cout << result.summary.verdict << "\n";
  std::cerr << fmt::format(
      "hilemu scenario: {} on {}: {} runs in {:.3g} s wall clock; wrote {} (one CSV per run, "
      "the tables as CSV) and {}\n",
      definition.name, parameters.name, writer.files().size(), elapsed, directory.string(), summary.string());
  for (const std::string& note : result.summary.notes) std::cerr << "  note: " << note << "\n";
  write_junit(arguments, definition, parameters, result.summary);
  return result.summary.passed.value_or(true) ? 0 : 1;
}

// --signals LIST: output signal names (emulator::output_signals()), or a per-wheel signal's name
// without the wheel (slip_angle = its four wheels); "" = every signal.
std::vector<std::string> selected_signals(const std::string& list) {
  std::vector<std::string> selected;
  if (list.empty()) return selected;
  std::vector<std::string> names;
  for (const auto& signal : emulator::output_signals()) names.emplace_back(signal.name);
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, comma - start);
    start = comma + 1;
    if (name.empty()) continue;
    bool found = false;
    for (const std::string& signal : names) {
      const bool wheel_of =
          signal.size() > name.size() && signal.compare(0, name.size(), name) == 0 &&
          (signal.substr(name.size()) == "_front_left" || signal.substr(name.size()) == "_front_right" ||
           signal.substr(name.size()) == "_rear_left" || signal.substr(name.size()) == "_rear_right");
      if (signal == name || wheel_of) {
        selected.push_back(signal);
        found = true;
      }
    }
    if (!found) {
      std::vector<std::string> candidates = names;  // and the per-wheel signals' names without the wheel
      for (const std::string& signal : names) {
        const std::size_t suffix = signal.rfind("_front_left");
        if (suffix != std::string::npos && suffix + 11 == signal.size()) candidates.push_back(signal.substr(0, suffix));
      }
      throw UsageError("--signals: no output signal " + name + did_you_mean(name, candidates) +
                       "; the signals are those of docs/model.md (outputs), e.g. slip_angle,slip_ratio,"
                       "tire_vertical_force");
    }
  }
  return selected;
}

// A single run (a series writes a directory: run_series) and its files: the CSV time series written
// as the manoeuvre runs (`run_manoeuvre` with the CSV writer as its observer), removed when the run
// fails so that no half-written run is left behind, then the JSON summary, `extra`'s entries after
// the description's. What to print is the caller's.
struct WrittenRun {
  manoeuvres::ScenarioResult result;
  long long rows = 0;    // in the CSV
  double elapsed = 0.0;  // s of wall clock for the run
  std::filesystem::path csv;
  std::filesystem::path summary;
};

WrittenRun run_and_write(const ScenarioArguments& arguments, RunDescription description,
                         const std::vector<std::string>& signals,
                         const std::function<manoeuvres::ScenarioResult(manoeuvres::RunObserver&)>& run_manoeuvre,
                         const nlohmann::ordered_json& extra = nlohmann::ordered_json::object()) {
  WrittenRun written;
  written.csv = arguments.out;
  written.summary =
      arguments.summary.empty() ? default_summary_path(written.csv) : std::filesystem::path{arguments.summary};
  const auto started = std::chrono::steady_clock::now();
  try {
    CsvRunWriter writer{written.csv, arguments.every, signals};
    written.result = run_manoeuvre(writer);
    writer.close();
    written.rows = writer.rows();
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(written.csv, ignored);
    throw;
  }
  written.elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  description.csv_name = written.csv.filename().string();
  description.csv_every = arguments.every;
  nlohmann::ordered_json json = summary_json(description, written.result);
  for (const auto& [key, value] : extra.items()) json[key] = value;
  write_json(written.summary, json);
  return written;
}

// hilemu scenario inputs: the series from a CSV (by its header) or a CAN log (decoded by the DBC and
// mapping as a session would), run on the preset from rest at --speed.
int run_inputs_scenario(const ScenarioArguments& arguments, const emulator::VehicleParameters& parameters,
                        manoeuvres::RunSettings settings, manoeuvres::OptionValues options,
                        const manoeuvres::OptionValues& given, const RoadDescription& road,
                        const std::vector<std::string>& signals, bool step_given) {
  if (arguments.file.empty()) {
    throw UsageError("missing --file FILE: a CSV of inputs (docs/manoeuvres.md, inputs) or a CAN log of input frames");
  }
  const std::filesystem::path file = arguments.file;
  if (!std::filesystem::exists(file)) throw UsageError("--file " + file.string() + ": no such file or directory");
  const bool csv_file = file.extension() == ".csv";
  if (csv_file && (!arguments.dbc.empty() || !arguments.mapping.empty())) {
    throw UsageError("--dbc and --mapping decode a CAN log; " + file.string() + " is a CSV of model inputs");
  }
  if (arguments.max_duration && !(std::isfinite(*arguments.max_duration) && *arguments.max_duration > 0.0)) {
    throw UsageError(
        fmt::format("--max-duration must be a positive number of seconds, not {}", *arguments.max_duration));
  }
  // A recording replays with what it was recorded with (its DBC, mapping, initial speed, friction and
  // steering mode) unless the command line says otherwise, and always with its step: its inputs are
  // per tick of that step, so another --step is refused rather than ignored.
  std::optional<RecordingConfig> recorded;
  std::string dbc = arguments.dbc, mapping = arguments.mapping, steering_mode = arguments.steering_mode;
  std::optional<double> friction;
  if (given.contains("mu")) friction = options.at("mu");
  if (std::filesystem::is_directory(file)) {
    const std::filesystem::path config_file = file / std::string{recording_config_file};
    recorded = read_config(config_file);
    if (!recorded->scenario.empty()) {
      throw UsageError(config_file.string() + ": the session drove scenario " + recorded->scenario +
                       " itself: its driver's commands are not on the bus, so its inputs cannot be replayed offline");
    }
    const auto recorded_path = [&](const RecordedFile& recorded_file) {
      const std::filesystem::path path = recorded_file.path;
      return (path.is_relative() ? file / path : path).string();
    };
    if (dbc.empty()) dbc = recorded_path(recorded->dbc);
    if (mapping.empty() && arguments.dbc.empty()) mapping = recorded_path(recorded->mapping);
    if (steering_mode.empty()) steering_mode = recorded->steering_mode;
    if (!friction) friction = recorded->friction;
    if (!given.contains("speed")) options["speed"] = recorded->speed_kmh;
    if (step_given && settings.step_size != recorded->step_s) {
      throw UsageError(
          fmt::format("--step {:g} s: {} recorded its inputs per tick of {:g} s, the step its run takes; "
                      "leave --step out",
                      settings.step_size, file.string(), recorded->step_s));
    }
    settings.step_size = recorded->step_s;
  }
  const double speed = options.at("speed");
  const double mu = options.at("mu");
  if (!(speed >= 0.0 && speed <= max_initial_speed_kmh)) {
    throw UsageError(fmt::format("--speed: must be within [0, {:g}] km/h", max_initial_speed_kmh));
  }
  if (!(mu >= 0.0 && mu <= 3.0)) throw UsageError("--mu: must be within [0, 3]");
  if (!steering_mode.empty() && steering_mode != "wheel_angle" && steering_mode != "driver_torque") {
    throw UsageError("--steering-mode: '" + steering_mode + "' is not wheel_angle or driver_torque" +
                     did_you_mean(steering_mode, {"wheel_angle", "driver_torque"}));
  }
  std::vector<std::string> warnings;
  // Both are read as the run goes: a CSV by InputCsvSource (a first pass checks every row), a CAN log
  // decoded tick by tick from its frames (LogInputSource).
  emulator::VehicleInputs defaults;
  defaults.steering_mode = steering_mode == "driver_torque" ? emulator::SteeringInputMode::driver_torque
                                                            : emulator::SteeringInputMode::wheel_angle;
  defaults.road.friction_coefficient = {mu, mu, mu, mu};
  const double max_time = arguments.max_duration.value_or(default_max_input_seconds);
  std::optional<Setup> setup;  // the DBC and mapping a log is decoded with
  const auto open_source = [&](std::vector<std::string>& log_warnings) -> std::unique_ptr<manoeuvres::InputSource> {
    if (csv_file) {
      auto csv = std::make_unique<InputCsvSource>(file, defaults, max_time);
      for (const std::string& warning : csv->warnings()) log_warnings.push_back(warning);
      return csv;
    }
    return open_input_log(*setup, file, log_warnings, arguments.max_duration);
  };
  if (!csv_file) {
    SetupOptions setup_options;
    setup_options.vehicle = arguments.vehicle;
    setup_options.model = arguments.model;
    setup_options.step = settings.step_size;
    setup_options.dbc = dbc;
    setup_options.mapping = mapping;
    setup_options.friction = friction;
    setup_options.steering_mode = steering_mode;
    setup = load_setup(setup_options);
  }
  if (!arguments.write_inputs.empty()) {
    // From a source of its own, gone before the run's is opened (a log's frames are held once at a
    // time); the run's source reads the file again and gives the same warnings.
    std::vector<std::string> same_warnings;
    write_input_csv(arguments.write_inputs, *open_source(same_warnings));
  }
  const std::unique_ptr<manoeuvres::InputSource> source = open_source(warnings);
  const std::size_t samples = source->samples();

  RunDescription description;
  description.definition = &inputs_definition();
  description.parameters = &parameters;
  description.settings = &settings;
  description.driver_name = "inputs";
  description.road = road;
  nlohmann::ordered_json extra;
  extra["inputs"] = {{"file", file.filename().string()},
                     {"format", csv_file ? "csv" : "can_log"},
                     {"sha256", std::filesystem::is_directory(file) ? std::string{} : sha256_file(file)},
                     {"samples", samples}};
  const WrittenRun written = run_and_write(
      arguments, description, signals,
      [&](manoeuvres::RunObserver& writer) {
        manoeuvres::ScenarioResult result = manoeuvres::run_inputs(*source, speed / 3.6, parameters, settings, &writer);
        result.options = options;
        return result;
      },
      extra);
  for (const std::string& warning : warnings) std::cerr << "hilemu scenario: warning: " << warning << "\n";
  std::cerr << fmt::format(
      "hilemu scenario: inputs from {} ({} samples) on {}: {:.6g} s simulated ({} steps) in {:.3g} s wall clock; "
      "wrote {} ({} rows) and {}\n",
      file.string(), samples, parameters.name, written.result.simulated_time,
      std::llround(written.result.simulated_time / settings.step_size), written.elapsed, written.csv.string(),
      written.rows, written.summary.string());
  return 0;
}

int run(const ScenarioArguments& arguments, CLI::App& command) {
  const manoeuvres::ScenarioDefinition* definition = nullptr;
  const bool inputs = arguments.name == "inputs";
  if (!arguments.name.empty()) {
    definition = inputs ? &inputs_definition() : manoeuvres::find_scenario(arguments.name);
    if (!definition) {
      std::vector<std::string> names = scenario_names();
      names.push_back("inputs");
      throw UsageError("unknown scenario '" + arguments.name + "'" + did_you_mean(arguments.name, names) +
                       "; hilemu scenario --list shows them");
    }
  }
  if (arguments.list) {
    if (definition) {
      print_scenario(*definition);
    } else {
      print_catalogue();
    }
    return 0;
  }
  if (!definition) throw UsageError("missing scenario name; hilemu scenario --list shows them");

  std::vector<std::string> known;  // for suggestions: every option this scenario and the command accept
  for (const auto& spec : definition->options) known.push_back("--" + spec.name);
  for (const CLI::Option* option : command.get_options()) {
    for (const std::string& name : option->get_lnames()) known.push_back("--" + name);
  }
  for (const std::string& extra : command.remaining()) {
    if (extra.rfind("--", 0) == 0) {
      const std::string bare = extra.substr(0, extra.find('='));
      if (bare == "--faults" || bare == "--control") {
        // Options of `hilemu run`: they act on the frames a live run sends and receives, and an
        // offline scenario has no bus (docs/faults.md, docs/control.md).
        throw UsageError(bare +
                         " acts on the bus, and an offline scenario has none: run the scenario live, "
                         "hilemu run --scenario " +
                         arguments.name + " " + bare + " ... (with --lock-step for software in the loop)");
      }
      throw UsageError("unknown option " + bare + did_you_mean(bare, known));
    }
    throw UsageError("unexpected argument '" + extra + "'");
  }

  manoeuvres::OptionValues given;
  for (const auto& [name, option] : arguments.options) {
    if (option->count() == 0) continue;
    bool accepted = false;
    for (const auto& spec : definition->options) accepted = accepted || spec.name == name;
    if (!accepted) {
      std::vector<std::string> own;
      for (const auto& spec : definition->options) own.push_back("--" + spec.name);
      std::string list;
      for (const auto& item : own) list += " " + item;
      throw UsageError("scenario " + definition->name + " has no option --" + name + did_you_mean("--" + name, own) +
                       "; its options:" + list);
    }
    given[name] = arguments.values.at(name);
  }

  if (!inputs) {
    for (const auto& [set, name] : {std::pair{!arguments.file.empty(), "--file"},
                                    {!arguments.dbc.empty(), "--dbc"},
                                    {!arguments.mapping.empty(), "--mapping"},
                                    {!arguments.steering_mode.empty(), "--steering-mode"},
                                    {!arguments.write_inputs.empty(), "--write-inputs"},
                                    {arguments.max_duration.has_value(), "--max-duration"}}) {
      if (set) throw UsageError(std::string{name} + " belongs to hilemu scenario inputs (a drive from a file)");
    }
  } else {
    // Options an inputs run would accept and then ignore: refused, so that nobody believes they acted.
    const auto given_option = [&command](const std::string& name) { return command.get_option(name)->count() > 0; };
    if (given_option("--junit")) {
      throw UsageError(
          "--junit: scenario inputs judges nothing (no criterion, no verdict), so there is no JUnit report to "
          "write; its exit status says whether the drive ran (README \"Exit status\")");
    }
    for (const char* name : {"--driver", "--no-feedforward", "--kp", "--ki", "--kd"}) {
      if (given_option(name)) {
        throw UsageError(std::string{name} +
                         ": scenario inputs has no speed controller: the pedal and the pressures come from --file");
      }
    }
  }
  if (arguments.vehicle.empty()) throw UsageError("missing --vehicle PRESET (a preset name or a .toml file)");
  if (arguments.out.empty()) {
    throw UsageError(definition->make_series
                         ? "missing --out DIRECTORY (scenario " + definition->name + " writes one CSV per run)"
                         : "missing --out FILE.csv");
  }
  emulator::VehicleParameters parameters;
  try {
    parameters = emulator::load_preset(arguments.vehicle, hil::preset_directories());
  } catch (const emulator::ParameterError& error) {
    throw UsageError(std::string{error.what()} +
                     did_you_mean(arguments.vehicle, emulator::available_presets(hil::preset_directories())));
  }
  // The preset's .tir file: keys it does not know (file:line: warning: ...).
  for (const std::string& warning : parameters.tires.tir_warnings) std::cerr << warning << '\n';
  if (!arguments.tire.empty()) {
    // The override is checked like a preset value (stiffnesses the model needs, integrator stability);
    // the message points at the preset's keys and says that --tire made the choice.
    parameters.tires.model = tire_kind(arguments.tire);
    try {
      emulator::validate_vehicle_parameters(parameters);
    } catch (const emulator::ParameterError& error) {
      throw UsageError(std::string{error.what()} + " [the tire model was chosen by --tire " + arguments.tire + "]");
    }
  }
  manoeuvres::RunSettings settings;
  RoadDescription road;
  if (!arguments.road.empty()) {
    // A RoadError carries its file:line:column and exit status 2.
    const std::filesystem::path file = emulator::find_road(arguments.road, hil::road_directories());
    const emulator::RoadFile loaded = emulator::load_road(file);
    settings.road = loaded.road;
    road.given = true;
    road.file_name = file.filename().string();
    road.sha256 = sha256_file(file);
    road.description = loaded.description;
    road.segments = loaded.segments;
    road.patches = loaded.patches;
  }
  settings.step_size = arguments.step;
  if (!(settings.step_size >= emulator::min_step_size && settings.step_size <= emulator::max_step_size)) {
    throw UsageError(fmt::format("--step: {:g} s is outside [{:g}, {:g}] s", settings.step_size,
                                 emulator::min_step_size, emulator::max_step_size));
  }
  if (!arguments.model.empty()) settings.model = model_kind(arguments.model);
  settings.speed_controller = driver_settings(arguments.driver);
  settings.speed_controller.feedforward = !arguments.no_feedforward;
  for (auto [value, name, gain] : {std::tuple{arguments.kp, "--kp", &settings.speed_controller.proportional_gain},
                                   std::tuple{arguments.ki, "--ki", &settings.speed_controller.integral_gain},
                                   std::tuple{arguments.kd, "--kd", &settings.speed_controller.derivative_gain}}) {
    if (std::isnan(value)) continue;
    if (!(value >= 0.0 && std::isfinite(value))) throw UsageError(std::string{name} + ": must be a finite number >= 0");
    *gain = value;
  }
  if (arguments.every < 1) throw UsageError("--every: must be at least 1");

  const std::vector<std::string> signals = selected_signals(arguments.signals);
  if (definition->make_series) return run_series(*definition, parameters, settings, given, arguments, road, signals);
  if (inputs) {
    return run_inputs_scenario(arguments, parameters, settings, manoeuvres::scenario_options(*definition, given), given,
                               road, signals, command.get_option("--step")->count() > 0);
  }

  RunDescription description;
  description.definition = definition;
  description.parameters = &parameters;
  description.settings = &settings;
  description.driver_name = arguments.driver;
  description.road = road;
  const WrittenRun written = run_and_write(arguments, description, signals, [&](manoeuvres::RunObserver& writer) {
    return manoeuvres::run_scenario(*definition, parameters, settings, given, &writer);
  });
  const manoeuvres::ScenarioResult& result = written.result;
  write_junit(arguments, *definition, parameters, result.summary);

  // The steps run, not the recording's samples: a run longer than the recording's limit is recorded decimated.
  const double simulated = result.simulated_time;
  std::cerr << fmt::format(
      "hilemu scenario: {} on {}: {:.6g} s simulated ({} steps) in {:.3g} s wall clock = {:.0f}x real "
      "time; wrote {} ({} rows) and {}\n",
      definition->name, parameters.name, simulated, std::llround(simulated / settings.step_size), written.elapsed,
      written.elapsed > 0.0 ? simulated / written.elapsed : 0.0, written.csv.string(), written.rows,
      written.summary.string());
  for (const std::string& note : result.summary.notes) std::cerr << "  note: " << note << "\n";
  if (road.given) {
    std::cerr << "  note: road " << road.file_name << " (sha256 " << road.sha256
              << ") replaced the scenario's own road (--mu options and its road layout)\n";
  }
  return 0;
}

}  // namespace

void add_scenario_command(CLI::App& app) {
  auto arguments = std::make_shared<ScenarioArguments>();
  auto* command =
      app.add_subcommand("scenario", "run an offline manoeuvre in simulated time, write CSV + JSON metrics");
  command->add_option("name", arguments->name, "scenario (hilemu scenario --list)");
  command->add_flag("--list", arguments->list, "list the scenarios, or the options of the named one");
  command->add_option("--vehicle", arguments->vehicle, "preset name (e.g. semar_t) or path to a .toml preset")
      ->check(not_empty);
  command
      ->add_option("--out", arguments->out,
                   "CSV file for the time series (a series scenario such as fmvss126: a directory, one CSV per run)")
      ->check(not_empty);
  command->add_option("--summary", arguments->summary, "JSON file for the metrics (default: --out with .json)")
      ->check(not_empty);
  command
      ->add_option("--junit", arguments->junit,
                   "write the verdict as JUnit XML to this file (one test case per criterion, e.g. each FMVSS 126 "
                   "run; for CI servers); the exit status is unchanged")
      ->check(not_empty);
  command
      ->add_option("--road", arguments->road,
                   "road file (docs/road.md) or shipped road name: friction per wheel path, grade and bank along "
                   "the distance travelled; replaces the scenario's own road")
      ->check(not_empty);
  command->add_option("--every", arguments->every, "write every N-th step to the CSV (default 10; 1 = every step)");
  command->add_option("--step", arguments->step, "model step size in s (default 0.001)");
  command->add_option("--tire", arguments->tire, "override the preset's tire model: " + emulator::tire_model_choices());
  command->add_option("--model", arguments->model, "override the preset's model: two_track, bicycle");
  command->add_option("--driver", arguments->driver,
                      "speed controller gains: seed001 (default, Kp 150 Ki 20 Kd 5 on wheel torque) or seed002 "
                      "(Kp 200 Ki 20 Kd 10 in percent)");
  command->add_flag("--no-feedforward", arguments->no_feedforward, "speed controller without feed-forward (PID only)");
  command->add_option("--kp", arguments->kp, "override the proportional gain of --driver (N*m/(m/s) or %/(m/s))");
  command->add_option("--ki", arguments->ki, "override the integral gain of --driver (N*m/m or %/m)");
  command->add_option("--kd", arguments->kd, "override the derivative gain of --driver (N*m*s^2/m or %*s^2/m)");
  command
      ->add_option("--file", arguments->file,
                   "scenario inputs: the drive, a CSV of model inputs (docs/manoeuvres.md) or a CAN log of input "
                   "frames (candump -l, or a recording directory)")
      ->check(not_empty);
  command->add_option("--dbc", arguments->dbc, "scenario inputs, CAN log: the DBC (default: the shipped one)")
      ->check(not_empty);
  command
      ->add_option("--mapping", arguments->mapping,
                   "scenario inputs, CAN log: the signal mapping (default: the DBC's .mapping.toml)")
      ->check(not_empty);
  command->add_option("--steering-mode", arguments->steering_mode,
                      "scenario inputs: wheel_angle or driver_torque, unless the inputs set it");
  command
      ->add_option("--write-inputs", arguments->write_inputs,
                   "scenario inputs: also write the inputs the run used as a CSV (e.g. a CAN log's, decoded)")
      ->check(not_empty);
  command
      ->add_option("--max-duration", arguments->max_duration,
                   fmt::format("scenario inputs, CAN log: refuse a log whose simulated time spans more than this "
                               "many seconds (default {:g}; its inputs are held per tick, 176 bytes each)",
                               hil::default_max_replay_seconds))
      ->type_name("S");
  command->add_option("--signals", arguments->signals,
                      "output signals in the CSV (a series: in each run's CSV), comma-separated (a per-wheel name "
                      "without the wheel selects all four, e.g. slip_angle,slip_ratio,tire_vertical_force); default: "
                      "every signal");

  // The scenarios' numeric options, each registered once; which scenario takes which is checked later.
  std::map<std::string, std::pair<manoeuvres::OptionSpec, std::vector<std::string>>> union_of_options;
  for (const auto& definition : manoeuvres::scenario_catalogue()) {
    for (const auto& spec : definition.options) {
      auto& entry = union_of_options[spec.name];
      if (entry.second.empty()) entry.first = spec;
      entry.second.push_back(definition.name);
    }
  }
  std::map<std::string, bool> same_help;  // one meaning everywhere: show it; else point to --list
  for (const auto& definition : manoeuvres::scenario_catalogue()) {
    for (const auto& spec : definition.options) {
      const auto [entry, inserted] = same_help.emplace(spec.name, true);
      if (!inserted && union_of_options.at(spec.name).first.help != spec.help) entry->second = false;
    }
  }
  for (const auto& [name, entry] : union_of_options) {
    std::string users;
    for (const auto& scenario : entry.second) users += (users.empty() ? "" : ", ") + scenario;
    const std::string help = same_help.at(name) ? entry.first.help : "see hilemu scenario NAME --list";
    auto* option = command->add_option("--" + name, arguments->values[name], help + " [" + users + "]");
    option->type_name(entry.first.unit == "-" ? "NUMBER" : entry.first.unit);
    arguments->options[name] = option;
  }
  command->allow_extras();
  command->callback([arguments, command] { command_exit_status() = run(*arguments, *command); });
}

}  // namespace hilemu::hil
