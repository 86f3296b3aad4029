#pragma once
// Reads vehicle presets (TOML, units in the key names) into VehicleParameters.
// Every problem is reported as `file:line:column: error: <key>: <what>`: syntax errors, unknown keys
// (with the closest valid key suggested), missing keys, wrong types and physically impossible values.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "common/error.hpp"
#include "emulator/vehicle_parameters.hpp"

namespace hilemu::emulator {

// A preset that does not load or is physically impossible: exit status 2.
class ParameterError : public Error {
 public:
  using Error::Error;
};

// Parses one preset file. Throws ParameterError.
VehicleParameters load_vehicle_parameters(const std::filesystem::path& file);
// Parses preset text; `source_name` is used in messages in place of a file name. Throws ParameterError.
VehicleParameters parse_vehicle_parameters(std::string_view text, const std::string& source_name);

// Checks cross-field physics (static stability, loads, ...). Throws ParameterError naming `source`.
void validate_vehicle_parameters(const VehicleParameters& parameters);

// Presets by name are looked up in directories the caller gives, in order. The emulator does not decide
// where a program's data lives (installed, in a build tree, $HILEMU_DATA_DIR: hil/data_directories.hpp
// does, for hilemu); without directories it uses this one: the source tree's emulator/presets as of
// configure time, which serves tests, benchmarks and library users working in the build tree.
std::vector<std::filesystem::path> source_preset_directories();
// Names (file stems) of every preset in `directories`, sorted, without duplicates.
std::vector<std::string> available_presets(
    const std::vector<std::filesystem::path>& directories = source_preset_directories());
// `name_or_path` is a preset name (e.g. "semar_t") or a path to a .toml file. Throws ParameterError
// listing the directories searched and the presets available when nothing matches.
std::filesystem::path find_preset(const std::string& name_or_path,
                                  const std::vector<std::filesystem::path>& directories = source_preset_directories());
// find_preset + load_vehicle_parameters.
VehicleParameters load_preset(const std::string& name_or_path,
                              const std::vector<std::filesystem::path>& directories = source_preset_directories());

}  // namespace hilemu::emulator
