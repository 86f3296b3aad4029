#include "dbc/value_table.hpp"

#include <algorithm>

namespace hilemu::dbc {

const std::string* ValueDescriptions::find(std::int64_t raw) const noexcept {
  const auto it = std::lower_bound(entries_.begin(), entries_.end(), raw,
                                   [](const ValueDescription& entry, std::int64_t key) { return entry.value < key; });
  if (it == entries_.end() || it->value != raw) return nullptr;
  return &it->description;
}

std::optional<std::int64_t> ValueDescriptions::find_value(std::string_view description) const noexcept {
  for (const ValueDescription& entry : entries_) {
    if (entry.description == description) return entry.value;
  }
  return std::nullopt;
}

}  // namespace hilemu::dbc
