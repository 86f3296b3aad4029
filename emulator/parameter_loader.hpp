#pragma once
// Reads vehicle presets (TOML, units in the key names) into VehicleParameters.
// Every problem is reported as `file:line:column: error: <key>: <what>`: syntax errors, unknown keys
// (with the closest valid key suggested), missing keys, wrong types and physically impossible values.

#include <cstdint>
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

// The highest friction coefficient a preset (Magic Formula peak factor D) or the command line may give:
// racing slicks reach about 1.8; more is no tire on any road.
inline constexpr double max_friction_coefficient = 2.0;

// The range a numeric preset key must lie in, in the unit of the file (docs/model.md §14 gives the
// reason for each). Values outside it, NaN and infinities are refused with the key's file:line:column.
struct ParameterRange {
  std::string key;   // "chassis.sprung_mass_kg"; the Magic Formula rows' coefficients: "tires.magic_formula B"
  std::string unit;  // "-" for a pure number
  double minimum = 0.0;
  double maximum = 0.0;
  bool minimum_excluded = false;  // (minimum, maximum]
};
std::vector<ParameterRange> parameter_ranges();

// A preset is a few kilobytes; a larger file is no preset (as for a DBC or a mapping).
inline constexpr std::uint64_t max_preset_file_bytes = std::uint64_t{4} << 20;  // 4 MiB

// Parses one preset file, a regular file of at most max_preset_file_bytes. Throws ParameterError.
VehicleParameters load_vehicle_parameters(const std::filesystem::path& file);
// Parses preset text; `source_name` is used in messages in place of a file name, and a relative
// tires.tir_file is looked up next to it. Throws ParameterError.
VehicleParameters parse_vehicle_parameters(std::string_view text, const std::string& source_name);
// The same for text that is not the file's own (a sweep's edited copy of a preset): named `source_name`
// in messages, its relative tires.tir_file looked up in `directory` (the preset file's).
VehicleParameters parse_vehicle_parameters(std::string_view text, const std::string& source_name,
                                           const std::filesystem::path& directory);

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
