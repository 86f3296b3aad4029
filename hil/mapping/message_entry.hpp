#pragma once
// What an [inputs.NAME] and an [outputs.NAME] entry have in common, read once for both: the entry
// is a table of known keys, names a message of the database, sits on one bus, and maps signals of
// that message (not its counter or CRC) in its `signals` table. The input and output resolvers add
// only what differs: timeouts and fail-safe values, or cycles, sources and pages.

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "can/timed_frame.hpp"
#include "dbc/message.hpp"
#include "hil/mapping/resolution.hpp"

namespace hilemu::hil::mapping {

struct MessageEntry {
  std::string name;           // the message name, the entry's key
  std::string context;        // "[inputs.NAME]": how messages name the entry
  toml::source_region where;  // the entry's key in the file
  const toml::table* table = nullptr;
  const dbc::Message* message = nullptr;
  std::uint32_t message_index = 0;  // in Database::messages()
  can::Channel bus = 0;
};

// The entry `section.name` (`section` is "inputs" or "outputs"): a table with only `allowed` keys,
// naming a message the database has, on the bus it names (bus_section.hpp). Nullopt when it is
// unusable (already reported).
std::optional<MessageEntry> open_message_entry(Resolution& resolution, std::string_view section, const toml::key& name,
                                               const toml::node& node, std::initializer_list<std::string_view> allowed);

// Copies the entry's message, index, name and bus into an InputMapping or OutputMapping.
template <typename MessageMapping>
void take_message(const MessageEntry& entry, MessageMapping& mapping) {
  mapping.name = entry.name;
  mapping.bus = entry.bus;
  mapping.message = entry.message;
  mapping.message_index = entry.message_index;
}

// How one entry of the `signals` table is resolved: the signal's index in the message, its key in
// the file, its value, and the context "[inputs.NAME] signal 'SIGNAL'".
using SignalResolver = std::function<void(std::uint32_t index, const toml::source_region& where,
                                          const toml::node& value, const std::string& context)>;

// Calls `resolve` for each entry of the `signals` table that names a signal of the message other
// than a `reserved` one (counter, CRC: reported with `reserved_reason`). False when the table is
// missing (reported, with `hint` saying what to write), not a table (reported) or empty.
bool for_each_signal(Resolution& resolution, const MessageEntry& entry, std::string_view hint,
                     const std::vector<std::uint32_t>& reserved, std::string_view reserved_reason,
                     const SignalResolver& resolve);

}  // namespace hilemu::hil::mapping
