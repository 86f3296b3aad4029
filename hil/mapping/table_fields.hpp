#pragma once
// Reading the keys of one mapping table with their expected types. A key of the wrong type, or one
// the table does not know, is reported at the key (with the closest known keys) and read as absent,
// so that resolving goes on and finds the next mistake too.

#include <chrono>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "hil/mapping/diagnostics.hpp"

namespace hilemu::hil::mapping {

// An integer or floating-point node as a double.
std::optional<double> number_of(const toml::node& node);

// `node` as a table, or null (reported: "expected a table").
const toml::table* expect_table(Diagnostics& diagnostics, const toml::node& node, std::string_view context);
// Reports every key of `table` that is not in `allowed`.
void check_keys(Diagnostics& diagnostics, const toml::table& table, std::initializer_list<std::string_view> allowed,
                std::string_view context);

// The value of `key`: nullopt when it is absent or has the wrong type (reported).
std::optional<double> read_number(Diagnostics& diagnostics, const toml::table& table, std::string_view key,
                                  std::string_view context);
// A duration in milliseconds (every `*_ms` key): a finite number, positive (or at least 0 when
// `zero_allowed`) and at most max_duration_ms, checked before it is converted to nanoseconds.
// nullopt when absent or wrong (reported at the value, naming the key, the value and the bound).
inline constexpr double max_duration_ms = 3.6e6;  // 1 hour
std::optional<std::chrono::nanoseconds> read_duration_ms(Diagnostics& diagnostics, const toml::table& table,
                                                         std::string_view key, std::string_view context,
                                                         bool zero_allowed);
std::optional<bool> read_bool(Diagnostics& diagnostics, const toml::table& table, std::string_view key,
                              std::string_view context);
std::optional<std::string> read_string(Diagnostics& diagnostics, const toml::table& table, std::string_view key,
                                       std::string_view context);

}  // namespace hilemu::hil::mapping
