#pragma once
// Reading a signal mapping file (TOML, docs/mapping.md) and resolving it against a DBC database.
// Every problem is reported, not just the first, as
//   file:line:column: error: [inputs.DRIVER_STEERING] signal 'SteeringAngle': no such signal in
//   DRIVER_STEERING (0x100) (did you mean 'SteeringWheelAngleCommand'?)
// naming the message and signal, with the closest existing names (common/name_suggestion.hpp).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dbc/database.hpp"
#include "hil/signal_mapping.hpp"

namespace hilemu::hil {

struct MappingLoadResult {
  std::optional<SignalMapping> mapping;  // empty when there are errors
  std::vector<std::string> errors;       // the first mapping::max_listed_diagnostics by position
  std::uint64_t error_count = 0;         // all of them
  std::vector<std::string> warnings;
  bool ok() const noexcept { return mapping.has_value(); }
};

// A mapping is a few kilobytes; it is read only from a regular file of at most this size (a FIFO would
// block, /dev/zero never end).
inline constexpr std::uint64_t max_mapping_file_bytes = std::uint64_t{4} << 20;  // 4 MiB

MappingLoadResult load_mapping(const std::filesystem::path& file, const dbc::Database& database);
// The same from text; `source_name` stands for the file name in messages.
MappingLoadResult parse_mapping(std::string_view text, const std::string& source_name, const dbc::Database& database);

// A human-readable table of a resolved mapping (hilemu run --check).
std::string describe(const SignalMapping& mapping);

}  // namespace hilemu::hil
