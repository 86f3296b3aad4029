#pragma once
// A fault as a live command gives it (`fault.inject`, docs/control.md): one JSON object with the
// keys of a [[fault]] table (docs/faults.md). Without `start` the fault starts at the tick the
// command takes effect; `duration` counts from there. Checked by the same builder as the schedule.

#include <string_view>

#include "hil/faults/fault_builder.hpp"
#include "hil/faults/fault_spec.hpp"

namespace hilemu::hil::faults {

// Throws FaultError: not JSON, not an object, a value that is an array/object/null, or what the
// builder finds (each located as `fault.KEY: error: ...`).
FaultSpec fault_from_json(std::string_view json, const FaultContext& context);

}  // namespace hilemu::hil::faults
