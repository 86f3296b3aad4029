#pragma once
// The [inputs] table: the messages the emulator receives, each with its timeout (default ten
// cycles), whether the run waits for it, its end-to-end protection and its signals. Sorted into
// database order, so that the session finds a frame's input by the message index.

#include <toml++/toml.h>

#include "hil/mapping/resolution.hpp"

namespace hilemu::hil::mapping {

void resolve_inputs(Resolution& resolution, const toml::node& inputs);

}  // namespace hilemu::hil::mapping
