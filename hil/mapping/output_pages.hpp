#pragma once
// The pages of a sent message: one per multiplexer value that a mapped signal needs (or the whole
// message when it is not multiplexed), each with a frame template holding every unmapped signal at
// its start value, so that the scheduler only encodes the mapped signals per transmission.

#include <vector>

#include <toml++/toml.h>

#include "dbc/message.hpp"
#include "hil/mapping/diagnostics.hpp"
#include "hil/signal_mapping.hpp"

namespace hilemu::hil::mapping {

// Fills output.pages; false when the message's multiplexing or start values do not allow it (reported).
bool build_pages(Diagnostics& diagnostics, const dbc::Message& message, std::vector<OutputSignalMapping> signals,
                 OutputMapping& output, const toml::source_region& where, const std::string& context);

}  // namespace hilemu::hil::mapping
