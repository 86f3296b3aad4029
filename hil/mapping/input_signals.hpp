#pragma once
// One received signal of an [inputs.NAME] entry: the model input it feeds (each input by one signal
// only), the conversion from the signal's unit, the choices, and the fail-safe and initial values,
// which the file gives in the signal's unit or as value names and the session keeps in model units.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "dbc/message.hpp"
#include "hil/mapping/diagnostics.hpp"
#include "hil/signal_mapping.hpp"

namespace hilemu::hil::mapping {

// Model input name -> the entry that feeds it, "[inputs.NAME] signal 'SIGNAL' (file:line:column)".
using FedInputs = std::map<std::string_view, std::string>;

std::optional<InputSignalMapping> resolve_input_signal(Diagnostics& diagnostics, FedInputs& fed_inputs,
                                                       const dbc::Message& message, std::uint32_t index,
                                                       const toml::source_region& where, const toml::node& entry,
                                                       const std::string& context);

}  // namespace hilemu::hil::mapping
