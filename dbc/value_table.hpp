#pragma once
// Names for raw values: a signal's VAL_ entries or a named VAL_TABLE_. Used for display ("P", "D",
// "STANDSTILL") and for encoding by name; never for arithmetic.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dbc/diagnostic.hpp"

namespace hilemu::dbc {

struct ValueDescription {
  std::int64_t value = 0;  // raw value (64-bit unsigned values above INT64_MAX wrap, as their bits)
  std::string description;
};

// Entries sorted by value, unique values.
class ValueDescriptions {
 public:
  ValueDescriptions() = default;
  explicit ValueDescriptions(std::vector<ValueDescription> sorted_unique) : entries_(std::move(sorted_unique)) {}

  std::span<const ValueDescription> entries() const noexcept { return entries_; }
  bool empty() const noexcept { return entries_.empty(); }
  // The name of `raw`, or nullptr.
  const std::string* find(std::int64_t raw) const noexcept;
  // The raw value named `description` (exact match), if any.
  std::optional<std::int64_t> find_value(std::string_view description) const noexcept;

 private:
  std::vector<ValueDescription> entries_;
};

struct ValueTable {
  std::string name;
  ValueDescriptions values;
  SourceLocation location;
};

}  // namespace hilemu::dbc
