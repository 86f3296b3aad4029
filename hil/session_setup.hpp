#pragma once
// What `hilemu run` and `hilemu replay` both do before the first tick: find and load the DBC, the
// signal mapping and the vehicle preset, resolve the command-line options into SessionOptions and
// build the Session. One place, so that a replay sets the session up exactly as the run did.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/error.hpp"
#include "dbc/database.hpp"
#include "emulator/vehicle.hpp"
#include "emulator/vehicle_parameters.hpp"
#include "hil/session.hpp"
#include "hil/signal_mapping.hpp"

namespace hilemu::hil {

// `hilemu run --scenario`'s pause between runs, s: a run's analysis takes milliseconds (the FMVSS 126
// filters), far less than this; the longest pause accepted.
inline constexpr double default_between_runs = 0.25;
inline constexpr double max_between_runs = 600.0;

// The options as the user gives them (CLI units: km/h, s).
struct SetupOptions {
  std::string vehicle = "semar_t";  // preset name or TOML file
  std::string model;                // "", "two_track" or "bicycle"
  double step = emulator::default_step_size;
  std::string dbc;      // "": the shipped database
  std::string mapping;  // "": <dbc name>.mapping.toml next to the DBC
  double speed_kmh = 0.0;
  std::optional<double> friction;
  std::string steering_mode;  // "", "wheel_angle" or "driver_torque"
  // `hilemu run --scenario NAME [--scenario-option NAME=VALUE ...]`: a manoeuvre of `hilemu scenario
  // --list` driven inside the session (SessionOptions::scenario); "" for none.
  std::string scenario;
  std::map<std::string, double, std::less<>> scenario_options;  // as given (the rest: defaults)
  std::string scenario_driver = "seed001";                      // speed controller gains: seed001 or seed002
  bool driver_override = false;  // --driver-override: fresh bus inputs win over the scenario's driver
  // --between-runs S: with a scenario, the pause after each run while it is analysed off the loop's
  // thread (SessionOptions::between_runs); 0: analysed inside the tick that ends it.
  double between_runs = default_between_runs;
  // --road FILE|NAME: a road file or a shipped road's name (docs/road.md, Live); "" for none.
  std::string road;
  // --faults FILE: a fault schedule (docs/faults.md); "" for none.
  std::string faults;
};

// The initial speed a run may start at: above any road vehicle's top speed, far below the speeds at
// which the model's forces overflow (1e308 km/h gave NaN outputs broadcast as zeros).
inline constexpr double max_initial_speed_kmh = 400.0;

// Bad usage (an option's value) or a file that does not load: exit status 2. The message may span
// lines (every diagnostic of a DBC or mapping, with file:line:column).
class SetupError : public Error {
 public:
  using Error::Error;
};

// The largest DBC, mapping or vehicle preset read. Real ones are kilobytes (the shipped DBC is under
// 20 KiB, production DBCs a few MiB); the limit only bounds what a hostile or mistaken name costs.
inline constexpr std::uint64_t max_setup_file_bytes = std::uint64_t{64} << 20;  // 64 MiB

// A set-up file read once, as a regular file within max_setup_file_bytes: what is loaded and what
// a recording hashes are these same bytes.
struct SetupFile {
  std::filesystem::path path;  // absolute
  std::string bytes;
};

// Set-up files already read (by `hilemu replay`, which checks their SHA-256 first): load_setup parses
// these bytes instead of reading the option's file again.
struct SetupFiles {
  std::optional<SetupFile> dbc;
  std::optional<SetupFile> mapping;
  std::optional<SetupFile> vehicle;
  std::optional<SetupFile> road;
  std::optional<SetupFile> faults;
};

// Reads `path` (made absolute) as a set-up file. Throws common's FileReadError (not a regular file,
// too large, no such file).
SetupFile read_setup_file(const std::filesystem::path& path);

struct Setup {
  SetupOptions options;
  std::filesystem::path dbc_path;      // absolute
  std::filesystem::path mapping_path;  // absolute
  std::filesystem::path vehicle_path;  // absolute: the preset file found for options.vehicle
  std::filesystem::path road_path;     // absolute: the road file found for options.road ("" without)
  // The bytes loaded from each, for the SHA-256 a recording pins (the file is not read twice).
  std::string dbc_bytes;
  std::string mapping_bytes;
  std::string vehicle_bytes;
  std::string road_bytes;
  std::filesystem::path faults_path;  // absolute: the fault schedule ("" without)
  std::string faults_bytes;
  std::unique_ptr<dbc::Database> database;
  std::unique_ptr<SignalMapping> mapping;  // refers to *database
  emulator::VehicleParameters parameters;
  std::optional<emulator::ModelKind> model;  // the --model override
  SessionOptions session_options;
  std::vector<std::string> warnings;  // DBC, mapping and the preset's .tir file warnings, for the log

  emulator::ModelKind model_kind() const noexcept { return model.value_or(parameters.model); }
  // A fresh session at tick 0 (throws SetupError for a step the model or the session refuses).
  std::unique_ptr<Session> make_session(NoticeSink* notices = nullptr) const;
};

// Throws SetupError; a file that is not a regular file or is too large: FileReadError.
Setup load_setup(const SetupOptions& options, const SetupFiles& files = {});

// What to call the arguments of a scenario in an error: the options' names on the command line,
// a control command's keys live (hil/control).
struct ScenarioArgumentNames {
  std::string name;
  std::string options;
  std::string driver;
};

// The scenario `name` with these options (the rest: defaults) and speed controller ("seed001",
// "seed002") for a session of `setup` (its vehicle, step, model and road), its first run made once
// to check the options. Throws SetupError naming the argument (`where`).
std::shared_ptr<const ScenarioDrive> make_scenario_drive(const Setup& setup, const std::string& name,
                                                         const std::map<std::string, double, std::less<>>& options,
                                                         const std::string& driver, const ScenarioArgumentNames& where);

// The shipped database, hilemu_vehicle.dbc, in the first of data_directories() that has it.
// Throws SetupError (usage) listing the places searched.
std::filesystem::path default_dbc();

std::string_view to_string(emulator::ModelKind kind);          // "two_track", "bicycle"
std::string_view to_string(emulator::SteeringInputMode mode);  // "wheel_angle", "driver_torque"

}  // namespace hilemu::hil
