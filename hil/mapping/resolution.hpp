#pragma once
// What every part of the mapping resolver works on: the problems found so far, the database the
// names refer to, and the mapping being built. One value handed from section to section, so that
// each section is a plain function of the part of the file it reads.

#include <vector>

#include <toml++/toml.h>

#include "dbc/database.hpp"
#include "hil/mapping/diagnostics.hpp"
#include "hil/signal_mapping.hpp"

namespace hilemu::hil::mapping {

struct Resolution {
  Resolution(std::string source, const dbc::Database& database_in)
      : diagnostics(std::move(source)), database(database_in) {}

  Diagnostics diagnostics;
  const dbc::Database& database;
  SignalMapping mapping;
  // Where each bus of mapping.buses is named in the file; empty without a [buses] table.
  std::vector<toml::source_region> bus_places;
};

}  // namespace hilemu::hil::mapping
