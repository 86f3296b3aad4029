#include "hil/mapping/table_fields.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

namespace hilemu::hil::mapping {

std::optional<double> number_of(const toml::node& node) {
  if (const auto* integer = node.as_integer()) return static_cast<double>(integer->get());
  if (const auto* floating = node.as_floating_point()) return floating->get();
  return std::nullopt;
}

const toml::table* expect_table(Diagnostics& diagnostics, const toml::node& node, std::string_view context) {
  const toml::table* table = node.as_table();
  if (table == nullptr) diagnostics.error(node.source(), context, "expected a table");
  return table;
}

void check_keys(Diagnostics& diagnostics, const toml::table& table, std::initializer_list<std::string_view> allowed,
                std::string_view context) {
  for (auto&& [key, node] : table) {
    if (std::find(allowed.begin(), allowed.end(), key.str()) != allowed.end()) continue;
    std::vector<std::string> names(allowed.begin(), allowed.end());
    diagnostics.error(key.source(), context,
                      fmt::format("unknown key '{}'{}; expected one of {}", key.str(), did_you_mean(key.str(), names),
                                  quoted_list(names)));
  }
}

std::optional<double> read_number(Diagnostics& diagnostics, const toml::table& table, std::string_view key,
                                  std::string_view context) {
  const toml::node* node = table.get(key);
  if (node == nullptr) return std::nullopt;
  const auto value = number_of(*node);
  if (!value) {
    diagnostics.error(node->source(), context, fmt::format("'{}' must be a number", key));
    return std::nullopt;
  }
  if (!std::isfinite(*value)) {
    diagnostics.error(node->source(), context, fmt::format("'{}' must be finite, not {}", key, *value));
    return std::nullopt;
  }
  return value;
}

std::optional<std::chrono::nanoseconds> read_duration_ms(Diagnostics& diagnostics, const toml::table& table,
                                                         std::string_view key, std::string_view context,
                                                         bool zero_allowed) {
  const auto value = read_number(diagnostics, table, key, context);
  if (!value) return std::nullopt;
  const toml::node* node = table.get(key);
  if (zero_allowed ? *value < 0.0 : *value <= 0.0) {
    diagnostics.error(node->source(), context,
                      fmt::format("'{}' = {:g} must be {}", key, *value, zero_allowed ? "at least 0" : "positive"));
    return std::nullopt;
  }
  if (*value > max_duration_ms) {
    diagnostics.error(node->source(), context,
                      fmt::format("'{}' = {:g} is over the limit of {:g} ms (1 hour)", key, *value, max_duration_ms));
    return std::nullopt;
  }
  // Bounded above, so the product fits an int64 of nanoseconds with a wide margin.
  const auto duration = std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(*value * 1e6)));
  if (!zero_allowed && duration.count() == 0) {
    // 1e-300 would be a timeout of 0 ns: every frame late, the input in fail-safe from its first tick.
    diagnostics.error(node->source(), context,
                      fmt::format("'{}' = {:g} is below 1e-6 ms, the resolution of a duration", key, *value));
    return std::nullopt;
  }
  return duration;
}

std::optional<bool> read_bool(Diagnostics& diagnostics, const toml::table& table, std::string_view key,
                              std::string_view context) {
  const toml::node* node = table.get(key);
  if (node == nullptr) return std::nullopt;
  if (const auto* value = node->as_boolean()) return value->get();
  diagnostics.error(node->source(), context, fmt::format("'{}' must be true or false", key));
  return std::nullopt;
}

std::optional<std::string> read_string(Diagnostics& diagnostics, const toml::table& table, std::string_view key,
                                       std::string_view context) {
  const toml::node* node = table.get(key);
  if (node == nullptr) return std::nullopt;
  if (const auto* value = node->as_string()) return value->get();
  diagnostics.error(node->source(), context, fmt::format("'{}' must be a string", key));
  return std::nullopt;
}

}  // namespace hilemu::hil::mapping
