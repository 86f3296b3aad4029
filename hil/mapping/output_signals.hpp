#pragma once
// One sent signal of an [outputs.NAME] entry: its source (a model output, a derived quantity, a
// status quantity), the conversion into the signal's unit, magnitude and wrap, the choices, and the
// values the signal can carry, beyond which the scheduler saturates.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "dbc/message.hpp"
#include "hil/mapping/diagnostics.hpp"
#include "hil/signal_mapping.hpp"

namespace hilemu::hil::mapping {

// `names`: the mapped input messages and the buses, whose status (status.input_timeout.NAME,
// status.bus_frames_sent.BUS) may be sent.
std::optional<OutputSignalMapping> resolve_output_signal(Diagnostics& diagnostics, const SourceNames& names,
                                                         const dbc::Message& message, std::uint32_t index,
                                                         const toml::source_region& where, const toml::node& entry,
                                                         const std::string& context);

}  // namespace hilemu::hil::mapping
