#include "hil/mapping/database_names.hpp"

#include <fmt/format.h>

#include "dbc/name_suggestion.hpp"

namespace hilemu::hil::mapping {

std::string message_label(const dbc::Message& message) {
  return fmt::format("{} (0x{:X})", message.name(), message.id());
}

const dbc::Message* find_message(Diagnostics& diagnostics, const dbc::Database& database, const std::string& name,
                                 const toml::source_region& where, std::string_view context) {
  const dbc::Message* message = database.find_message(name);
  if (message == nullptr) {
    diagnostics.error(
        where, context,
        fmt::format("no message '{}' in the database{}", name, suggested(dbc::suggest_message_names(database, name))));
    return nullptr;
  }
  if (message->name() != name) {  // found by the name the DBC abbreviates (docs/dbc.md, long names)
    diagnostics.warning(
        where, context,
        fmt::format("'{}' is the short name of message '{}' (SystemMessageLongSymbol)", name, message->name()));
  }
  if (!message->has_frame_id()) {
    diagnostics.error(where, context, fmt::format("message '{}' has no CAN id a frame can carry", name));
    return nullptr;
  }
  return message;
}

std::optional<std::uint32_t> find_signal(Diagnostics& diagnostics, const dbc::Message& message, const std::string& name,
                                         const toml::source_region& where, std::string_view context) {
  const auto index = message.signal_index(name);
  if (!index) {
    diagnostics.error(where, context,
                      fmt::format("no signal '{}' in {}{}", name, message_label(message),
                                  suggested(dbc::suggest_signal_names(message, name))));
  } else if (const std::string& found = message.signals()[*index].name(); found != name) {
    diagnostics.warning(where, context,
                        fmt::format("'{}' is the short name of signal '{}' (SystemSignalLongSymbol)", name, found));
  }
  return index;
}

}  // namespace hilemu::hil::mapping
