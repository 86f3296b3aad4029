#pragma once
// The one way a loader parses TOML text: toml::parse behind the key-depth check of toml_key_depth.hpp,
// so that no loader can forget it. Header-only: the common library itself links nothing but the
// standard library; the loaders that include this link toml++ already.

#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "common/toml_key_depth.hpp"

namespace hilemu::common {

// Throws toml::parse_error, located, for bad TOML and for keys nested deeper than max_toml_key_depth.
inline toml::table parse_toml(std::string_view text, const std::string& source_name) {
  if (const auto deep = find_deep_toml_key(text)) {
    throw toml::parse_error(deep_toml_key_message,
                            toml::source_position{static_cast<toml::source_index>(deep->line),
                                                  static_cast<toml::source_index>(deep->column)});
  }
  return toml::parse(text, source_name);
}

}  // namespace hilemu::common
