#pragma once
// The `faults` section of the exit summaries of `hilemu run` and `hilemu replay`: one child per
// fault of the run (name, kind, target, window in s, frames affected). Absent without faults.

#include "hil/session.hpp"
#include "hil/summary.hpp"

namespace hilemu::hil::faults {

void add_fault_section(Summary& summary, const Session& session);

}  // namespace hilemu::hil::faults
