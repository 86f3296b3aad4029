#pragma once
// The [buses] table: the CAN buses of the run, in file order (a bus's index is its can::Channel),
// each with its default SocketCAN interface and whether it carries CAN FD; and the `bus` key that
// puts each message on one of them. Without the table the run has one bus, `vehicle` on vcan0, so
// that one-bus mapping files keep working unchanged.

#include <toml++/toml.h>

#include "can/timed_frame.hpp"
#include "dbc/message.hpp"
#include "hil/mapping/resolution.hpp"

namespace hilemu::hil::mapping {

// Fills resolution.mapping.buses from the [buses] table, or with the one implicit bus when `buses`
// is null. Never leaves the list empty, so that the messages resolve (and report) even when the
// table is wrong.
void resolve_buses(Resolution& resolution, const toml::node* buses);

// The bus a message entry names with `bus = "NAME"`; without the key, the only bus (with several,
// an error). An FD message (DBC CAN FD, or longer than 8 bytes) on a classic bus is an error.
can::Channel resolve_message_bus(Resolution& resolution, const toml::table& entry, const dbc::Message& message,
                                 const toml::source_region& where, const std::string& context);

// After the messages: a warning for each declared bus that no message uses; the implicit bus
// carries CAN FD when one of its messages needs it.
void check_bus_use(Resolution& resolution);

}  // namespace hilemu::hil::mapping
