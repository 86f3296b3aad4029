#include "hil/mapping/message_entry.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "hil/mapping/bus_section.hpp"
#include "hil/mapping/database_names.hpp"
#include "hil/mapping/table_fields.hpp"

namespace hilemu::hil::mapping {

std::optional<MessageEntry> open_message_entry(Resolution& resolution, std::string_view section, const toml::key& name,
                                               const toml::node& node,
                                               std::initializer_list<std::string_view> allowed) {
  Diagnostics& diagnostics = resolution.diagnostics;
  MessageEntry entry;
  entry.name = std::string(name.str());
  entry.context = fmt::format("[{}.{}]", section, entry.name);
  entry.where = name.source();
  entry.table = expect_table(diagnostics, node, entry.context);
  if (entry.table == nullptr) return std::nullopt;
  check_keys(diagnostics, *entry.table, allowed, entry.context);
  entry.message = find_message(diagnostics, resolution.database, entry.name, entry.where, entry.context);
  if (entry.message == nullptr) return std::nullopt;
  entry.message_index = *resolution.database.message_index(entry.name);
  entry.bus = resolve_message_bus(resolution, *entry.table, *entry.message, entry.where, entry.context);
  return entry;
}

bool for_each_signal(Resolution& resolution, const MessageEntry& entry, std::string_view hint,
                     const std::vector<std::uint32_t>& reserved, std::string_view reserved_reason,
                     const SignalResolver& resolve) {
  Diagnostics& diagnostics = resolution.diagnostics;
  const toml::node* signals_node = entry.table->get("signals");
  if (signals_node == nullptr) {
    diagnostics.error(entry.where, entry.context, fmt::format("no signals: give {}", hint));
    return false;
  }
  const toml::table* signals = expect_table(diagnostics, *signals_node, entry.context + " signals");
  if (signals == nullptr || signals->empty()) return false;
  for (auto&& [key, value] : *signals) {
    const std::string signal_name(key.str());
    const auto index = find_signal(diagnostics, *entry.message, signal_name, key.source(), entry.context);
    if (!index) continue;
    const std::string context = fmt::format("{} signal '{}'", entry.context, signal_name);
    if (std::find(reserved.begin(), reserved.end(), *index) != reserved.end()) {
      diagnostics.error(key.source(), context, reserved_reason);
      continue;
    }
    resolve(*index, key.source(), value, context);
  }
  return true;
}

}  // namespace hilemu::hil::mapping
