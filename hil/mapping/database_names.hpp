#pragma once
// Finding the messages and signals a mapping file names in the DBC database; a name it lacks is
// reported with the closest names it has.

#include <cstdint>
#include <optional>
#include <string>

#include <toml++/toml.h>

#include "dbc/database.hpp"
#include "hil/mapping/diagnostics.hpp"

namespace hilemu::hil::mapping {

// "NAME (0x123)"
std::string message_label(const dbc::Message& message);

// The message, or null (reported) when the database lacks it or it has no CAN id a frame can carry.
const dbc::Message* find_message(Diagnostics& diagnostics, const dbc::Database& database, const std::string& name,
                                 const toml::source_region& where, std::string_view context);
// The signal's index in message.signals(), or nullopt (reported).
std::optional<std::uint32_t> find_signal(Diagnostics& diagnostics, const dbc::Message& message, const std::string& name,
                                         const toml::source_region& where, std::string_view context);

}  // namespace hilemu::hil::mapping
