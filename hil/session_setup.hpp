#pragma once
// What `hilemu run` and `hilemu replay` both do before the first tick: find and load the DBC, the
// signal mapping and the vehicle preset, resolve the command-line options into SessionOptions and
// build the Session. One place, so that a replay sets the session up exactly as the run did.

#include <filesystem>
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
};

// Bad usage (an option's value) or a file that does not load: exit status 2. The message may span
// lines (every diagnostic of a DBC or mapping, with file:line:column).
class SetupError : public Error {
 public:
  using Error::Error;
};

struct Setup {
  SetupOptions options;
  std::filesystem::path dbc_path;      // absolute
  std::filesystem::path mapping_path;  // absolute
  std::filesystem::path vehicle_path;  // absolute: the preset file found for options.vehicle
  std::unique_ptr<dbc::Database> database;
  std::unique_ptr<SignalMapping> mapping;  // refers to *database
  emulator::VehicleParameters parameters;
  std::optional<emulator::ModelKind> model;  // the --model override
  SessionOptions session_options;
  std::vector<std::string> warnings;  // DBC and mapping warnings, for the log

  emulator::ModelKind model_kind() const noexcept { return model.value_or(parameters.model); }
  // A fresh session at tick 0 (throws SetupError for a step the model or the session refuses).
  std::unique_ptr<Session> make_session(NoticeSink* notices = nullptr) const;
};

// Throws SetupError.
Setup load_setup(const SetupOptions& options);

// The shipped database, hilemu_vehicle.dbc, in the first of data_directories() that has it.
// Throws SetupError (usage) listing the places searched.
std::filesystem::path default_dbc();

std::string_view to_string(emulator::ModelKind kind);          // "two_track", "bicycle"
std::string_view to_string(emulator::SteeringInputMode mode);  // "wheel_angle", "driver_torque"

}  // namespace hilemu::hil
