#pragma once
// The [outputs] table: the messages the emulator sends, each with its cycle (default
// GenMsgCycleTime) and phase, its end-to-end protection, its signals and its pages. Resolved after
// the inputs, because an output may send an input's status and a message cannot be both.

#include <toml++/toml.h>

#include "hil/mapping/resolution.hpp"

namespace hilemu::hil::mapping {

void resolve_outputs(Resolution& resolution, const toml::node& outputs);

}  // namespace hilemu::hil::mapping
