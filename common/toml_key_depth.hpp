#pragma once
// The depth of a TOML file's keys, checked on its text before it is parsed. toml++ (the system's 3.x)
// recurses once per dotted-key segment and per table-header segment, with no limit of its own: a
// 100 KB line `a.a.a. ... = 1` overflows the stack (a crash in every loader, presets to a recording's
// config.toml). Arrays and inline tables it does limit itself. A plain scan of the text, no parsing:
// segments are counted at dots outside quoted keys, in a [header] up to its ']' and in a key up to its
// '='; lines inside a multi-line string are skipped.

#include <cstddef>
#include <optional>
#include <string_view>

namespace hilemu::common {

// The deepest any real file goes is a few levels (`[powertrain.combustion]`, `inputs.X.counter`).
inline constexpr std::size_t max_toml_key_depth = 64;

struct DeepTomlKey {
  std::size_t line = 0;    // 1-based
  std::size_t column = 0;  // 1-based, the key's (or the header's) first character
  std::size_t depth = 0;   // segments counted when the limit was passed
};

inline constexpr const char* deep_toml_key_message =
    "keys or table headers nested more than 64 deep (the most a file may nest: the TOML parser recurses "
    "once per level)";

// The first key or header with more than `limit` segments, or none.
std::optional<DeepTomlKey> find_deep_toml_key(std::string_view text, std::size_t limit = max_toml_key_depth);

}  // namespace hilemu::common
