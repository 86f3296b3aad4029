#pragma once
// The [model] table: how the model is driven (steering mode) and when it counts as standing still.

#include <toml++/toml.h>

#include "hil/mapping/resolution.hpp"

namespace hilemu::hil::mapping {

void resolve_model(Resolution& resolution, const toml::node& node);

}  // namespace hilemu::hil::mapping
