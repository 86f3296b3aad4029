#include "hil/session_setup.hpp"

#include <fmt/format.h>

#include "common/regular_file.hpp"
#include "dbc/diagnostic.hpp"
#include "dbc/parser.hpp"
#include "emulator/manoeuvres/scenarios.hpp"
#include "emulator/parameter_loader.hpp"
#include "emulator/road_loader.hpp"
#include "hil/faults/fault_schedule.hpp"
#include "hil/data_directories.hpp"
#include "hil/mapping_file.hpp"
#include "hil/name_suggestions.hpp"

namespace hilemu::hil {
namespace {

namespace fs = std::filesystem;

fs::path mapping_next_to(const fs::path& dbc) {
  fs::path mapping = dbc;
  mapping.replace_extension(".mapping.toml");
  return mapping;
}

std::optional<emulator::ModelKind> model_override(const std::string& name) {
  if (name.empty()) return std::nullopt;
  if (name == "two_track") return emulator::ModelKind::two_track;
  if (name == "bicycle") return emulator::ModelKind::bicycle;
  throw SetupError("--model: unknown model '" + name + "'" + did_you_mean(name, {"two_track", "bicycle"}));
}

std::optional<emulator::SteeringInputMode> steering_override(const std::string& name) {
  if (name.empty()) return std::nullopt;
  if (name == "wheel_angle") return emulator::SteeringInputMode::wheel_angle;
  if (name == "driver_torque") return emulator::SteeringInputMode::driver_torque;
  throw SetupError("--steering-mode: '" + name + "' is not wheel_angle nor driver_torque" +
                   did_you_mean(name, {"wheel_angle", "driver_torque"}));
}

// Values the model would integrate into NaN, or that are no road and no car, are usage errors:
// refused before anything is loaded, with the option's name.
void check_numeric_options(const SetupOptions& options) {
  if (!(options.step >= emulator::min_step_size && options.step <= emulator::max_step_size)) {
    throw SetupError(fmt::format("--step: {} s is outside [{}, {}] s", options.step, emulator::min_step_size,
                                 emulator::max_step_size));
  }
  if (!(options.speed_kmh >= 0.0 && options.speed_kmh <= max_initial_speed_kmh)) {
    throw SetupError(fmt::format("--speed: {} km/h is outside [0, {}] km/h", options.speed_kmh, max_initial_speed_kmh));
  }
  if (options.friction && !(*options.friction > 0.0 && *options.friction <= emulator::max_friction_coefficient)) {
    throw SetupError(fmt::format("--friction: {} is outside (0, {}], the friction coefficients of a road",
                                 *options.friction, emulator::max_friction_coefficient));
  }
}

fs::path absolute_path(const fs::path& path) {
  std::error_code error;
  fs::path result = fs::weakly_canonical(path, error);
  return error ? fs::absolute(path) : result;
}

// How messages name a file found from `given` (a path or a shipped file's name) at `found`: as given when
// it is that path, as a compiler names its files; the path found when `given` was a name.
std::string as_given(const std::string& given, const fs::path& found) {
  return absolute_path(given) == found ? given : found.string();
}

// The given file if there is one, else `path` read now.
SetupFile given_or_read(const std::optional<SetupFile>& given, const fs::path& path) {
  return given ? *given : read_setup_file(path);
}

std::shared_ptr<const ScenarioDrive> make_scenario_drive(const Setup& setup) {
  const SetupOptions& options = setup.options;
  // The scenario sets the start speed and the road: a --speed or --friction beside it would be
  // silently overridden, so it is refused with what to give instead.
  const emulator::manoeuvres::ScenarioDefinition* definition = emulator::manoeuvres::find_scenario(options.scenario);
  if (definition != nullptr && options.speed_kmh != 0.0) {
    throw SetupError("--speed: the scenario " + definition->name +
                     " sets the start speed; give it as --scenario-option speed=KMH where the scenario has that option "
                     "(hilemu scenario " +
                     definition->name + " --help)");
  }
  if (definition != nullptr && options.friction) {
    throw SetupError("--friction: the scenario " + definition->name +
                     " sets the road; give --scenario-option mu=MU (and mu-right=MU) or --road FILE|NAME");
  }
  return make_scenario_drive(setup, options.scenario, options.scenario_options, options.scenario_driver,
                             {"--scenario", "--scenario-option", "--scenario-driver"});
}

// The road of --road (or the replay's file): read within the road files' own limit, parsed with
// file:line:column errors (RoadError), and refused with what else would set the road. Precedence is
// not guessed: a road file, --friction and a mapping's road.* inputs each claim the whole road, so
// only one of them may be given (docs/road.md, Live).
void load_road_file(Setup& setup, const std::optional<SetupFile>& given) {
  const SetupOptions& options = setup.options;
  if (options.friction) {
    throw SetupError(
        "--friction and --road both set the road's friction: give one (a road of one friction is a road file "
        "with one segment; docs/road.md, Live)");
  }
  for (const InputMapping& input : setup.mapping->inputs) {
    for (const InputSignalMapping& signal : input.signals) {
      if (signal.input != nullptr && signal.input->name.starts_with("road.")) {
        throw SetupError(fmt::format(
            "{}: error: the mapping feeds {} from message {} (signal {}), and --road {} sets the whole road: "
            "give one of them (a road file, or the road from the bus; docs/road.md, Live)",
            signal.location, signal.input->name, input.name, signal.signal ? signal.signal->name() : "?",
            options.road));
      }
    }
  }
  SetupFile file;
  std::string name;  // in messages: as the user gave it, or the shipped road a name found
  if (given) {
    file = *given;
    name = file.path.string();
  } else {
    file.path = absolute_path(emulator::find_road(options.road, road_directories()));
    name = as_given(options.road, file.path);
    try {
      file.bytes = read_regular_file(file.path, emulator::max_road_file_bytes);
    } catch (const FileReadError& error) {
      throw emulator::RoadError(name + ": error: " + error.reason() + " (a road file: docs/road.md)");
    }
  }
  if (file.bytes.size() > emulator::max_road_file_bytes) {
    throw emulator::RoadError(fmt::format("{}: error: larger than {} bytes (a road file: docs/road.md)", name,
                                          emulator::max_road_file_bytes));
  }
  const emulator::RoadFile road = emulator::parse_road(file.bytes, name);
  setup.road_path = file.path;
  setup.road_bytes = std::move(file.bytes);
  setup.session_options.road = road.road;
}

void load_fault_file(Setup& setup, const std::optional<SetupFile>& given) {
  SetupFile file;
  std::string name;  // in messages: as the user gave it
  if (given) {
    file = *given;
    name = file.path.string();
  } else {
    file.path = absolute_path(setup.options.faults);
    name = setup.options.faults;
    try {
      file.bytes = read_regular_file(file.path, faults::max_fault_schedule_bytes);
    } catch (const FileReadError& error) {
      throw SetupError(name + ": error: " + error.reason() + " (a fault schedule: docs/faults.md)");
    }
  }
  const faults::FaultContext context{*setup.mapping, *setup.database,
                                     std::chrono::nanoseconds(std::llround(setup.options.step * 1e9))};
  setup.session_options.faults =
      std::make_shared<const faults::FaultSchedule>(faults::parse_fault_schedule(file.bytes, name, context));
  // A schedule without faults is how a faulted recording is replayed without them; in a run it may be a
  // mistake (a run meant to have faults passes without them): said, either way.
  if (setup.session_options.faults->faults.empty()) {
    setup.warnings.push_back(name + ": warning: no [[fault]] in the schedule: the run injects no fault");
  }
  setup.faults_path = file.path;
  setup.faults_bytes = std::move(file.bytes);
}

}  // namespace

SetupFile read_setup_file(const fs::path& path) {
  SetupFile file{absolute_path(path), {}};
  file.bytes = read_regular_file(file.path, max_setup_file_bytes);
  return file;
}

std::shared_ptr<const ScenarioDrive> make_scenario_drive(const Setup& setup, const std::string& name,
                                                         const std::map<std::string, double, std::less<>>& given,
                                                         const std::string& driver,
                                                         const ScenarioArgumentNames& where) {
  namespace manoeuvres = emulator::manoeuvres;
  const manoeuvres::ScenarioDefinition* definition = manoeuvres::find_scenario(name);
  if (definition == nullptr) {
    std::vector<std::string> names;
    for (const auto& known : manoeuvres::scenario_catalogue()) names.push_back(known.name);
    throw SetupError(where.name + ": unknown scenario '" + name + "'" + did_you_mean(name, names) +
                     " (hilemu scenario --list)");
  }
  manoeuvres::RunSettings settings;
  settings.step_size = setup.options.step;
  settings.model = setup.model;
  if (driver == "seed001") {
    settings.speed_controller = manoeuvres::SpeedControllerSettings::seed001();
  } else if (driver == "seed002") {
    settings.speed_controller = manoeuvres::SpeedControllerSettings::seed002();
  } else {
    throw SetupError(where.driver + ": unknown speed controller '" + driver + "'" +
                     did_you_mean(driver, {"seed001", "seed002"}));
  }
  auto drive = std::make_shared<ScenarioDrive>();
  drive->name = definition->name;
  drive->definition = definition;
  drive->parameters = setup.parameters;
  drive->settings = settings;
  drive->series = definition->make_series != nullptr;
  try {
    manoeuvres::OptionValues values(given.begin(), given.end());
    drive->options = manoeuvres::scenario_options(*definition, values);
    // Made once here so that a bad option fails at set-up, with the option's name, and the log can
    // say what the first run drives; each session makes its own.
    const auto series = manoeuvres::make_series(*definition, drive->parameters, drive->settings, drive->options);
    if (const manoeuvres::SeriesRun* first = series->next()) drive->first_run = first->manoeuvre;
  } catch (const manoeuvres::ScenarioError& error) {
    throw SetupError(where.options + ": " + error.what());
  }
  return drive;
}

fs::path default_dbc() {
  const std::vector<DataDirectory> places = data_directories();
  std::error_code error;
  for (const DataDirectory& place : places) {
    const fs::path candidate = place.dbc / "hilemu_vehicle.dbc";
    if (fs::is_regular_file(candidate, error)) return candidate;
  }
  std::string searched;
  for (const DataDirectory& place : places) searched += "\n  " + (place.dbc / "hilemu_vehicle.dbc").string();
  throw SetupError(
      "the shipped database hilemu_vehicle.dbc was not found; give --dbc, or set HILEMU_DATA_DIR to "
      "the folder holding dbc/ and presets/ (searched:" +
      searched + ")");
}

std::string_view to_string(emulator::ModelKind kind) {
  return kind == emulator::ModelKind::bicycle ? "bicycle" : "two_track";
}

std::string_view to_string(emulator::SteeringInputMode mode) {
  return mode == emulator::SteeringInputMode::driver_torque ? "driver_torque" : "wheel_angle";
}

Setup load_setup(const SetupOptions& options, const SetupFiles& files) {
  check_numeric_options(options);
  Setup setup;
  setup.options = options;
  setup.model = model_override(options.model);
  setup.session_options.initial_speed = options.speed_kmh / 3.6;
  setup.session_options.friction_coefficient = options.friction;
  setup.session_options.steering_mode = steering_override(options.steering_mode);

  const fs::path dbc_given = options.dbc.empty() ? default_dbc() : fs::path(options.dbc);
  SetupFile dbc_file = given_or_read(files.dbc, dbc_given);
  setup.dbc_path = dbc_file.path;
  setup.dbc_bytes = std::move(dbc_file.bytes);
  // Messages name a file as the user gave it (a compiler's habit: `my.dbc:12:3: error`); the setup
  // keeps its absolute path (a recording names it so).
  const std::string dbc_name = files.dbc ? setup.dbc_path.string() : dbc_given.string();
  dbc::LoadResult database = dbc::parse(setup.dbc_bytes, dbc_name);
  std::string errors;
  for (const auto& diagnostic : database.diagnostics) {
    if (diagnostic.severity == dbc::Severity::error) {
      errors += dbc::to_string(diagnostic) + "\n";
    } else {
      setup.warnings.push_back(dbc::to_string(diagnostic));
    }
  }
  if (!database.ok()) throw SetupError(errors + dbc_name + ": database not loaded");
  setup.database = std::make_unique<dbc::Database>(std::move(*database.database));

  fs::path mapping_path = options.mapping;
  if (mapping_path.empty() && !files.mapping) {
    mapping_path = mapping_next_to(setup.dbc_path);
    if (!fs::exists(mapping_path)) {
      throw SetupError(fmt::format("no mapping for {}: give --mapping FILE (or put {} next to it; see docs/mapping.md)",
                                   setup.dbc_path.string(), mapping_path.filename().string()));
    }
  }
  SetupFile mapping_file = given_or_read(files.mapping, mapping_path);
  setup.mapping_path = mapping_file.path;
  setup.mapping_bytes = std::move(mapping_file.bytes);
  const std::string mapping_name = files.mapping ? setup.mapping_path.string() : mapping_path.string();
  MappingLoadResult loaded = parse_mapping(setup.mapping_bytes, mapping_name, *setup.database);
  for (std::string& warning : loaded.warnings) setup.warnings.push_back(std::move(warning));
  if (!loaded.ok()) {
    errors.clear();
    for (const std::string& error : loaded.errors) errors += error + "\n";
    const std::string listed = loaded.error_count > loaded.errors.size()
                                   ? fmt::format(", the first {} listed", loaded.errors.size())
                                   : std::string();
    throw SetupError(errors + fmt::format("{}: {} error{}{}; mapping not loaded", mapping_name, loaded.error_count,
                                          loaded.error_count == 1 ? "" : "s", listed));
  }
  setup.mapping = std::make_unique<SignalMapping>(std::move(*loaded.mapping));

  SetupFile vehicle_file = given_or_read(
      files.vehicle, files.vehicle ? fs::path() : emulator::find_preset(options.vehicle, preset_directories()));
  setup.vehicle_path = vehicle_file.path;
  setup.vehicle_bytes = std::move(vehicle_file.bytes);
  // A relative tires.tir_file is found next to the preset's absolute path (a recording names the .tir
  // by the path found); messages name the preset as given when it was given as a path.
  setup.parameters = emulator::parse_vehicle_parameters(
      setup.vehicle_bytes, files.vehicle ? setup.vehicle_path.string() : as_given(options.vehicle, setup.vehicle_path),
      setup.vehicle_path.parent_path());
  for (const std::string& warning : setup.parameters.tires.tir_warnings) setup.warnings.push_back(warning);
  if (!options.road.empty() || files.road) load_road_file(setup, files.road);
  if (!options.faults.empty() || files.faults) load_fault_file(setup, files.faults);
  if (!options.scenario.empty()) setup.session_options.scenario = make_scenario_drive(setup);
  if (options.driver_override && options.scenario.empty()) throw SetupError("--driver-override needs --scenario NAME");
  setup.session_options.driver_override = options.driver_override;
  if (!(options.between_runs >= 0.0 && options.between_runs <= max_between_runs)) {
    throw SetupError(fmt::format("--between-runs {}: expected 0 to {} s", options.between_runs, max_between_runs));
  }
  setup.session_options.between_runs = options.between_runs;
  // Builds the model once, so that a bad --step is reported before anything starts.
  setup.make_session();
  return setup;
}

std::unique_ptr<Session> Setup::make_session(NoticeSink* notices) const {
  try {
    emulator::Vehicle vehicle(parameters, options.step, model);
    return std::make_unique<Session>(*database, *mapping, std::move(vehicle), session_options, notices);
  } catch (const std::invalid_argument& error) {
    throw SetupError(std::string("--step: ") + error.what());
  }
}

}  // namespace hilemu::hil
