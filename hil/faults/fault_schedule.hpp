#pragma once
// The fault schedule file (TOML, docs/faults.md): a seed and [[fault]] tables, each read into
// FaultFields with the file:line:column of every value and built by build_fault(). Every problem
// of every fault is reported at once, in file order.
//
//   seed = 1
//   [[fault]]
//   name = "yaw_offset"
//   kind = "offset"
//   signal = "YAW_ACCEL.YawRate"
//   start = 2.0
//   end = 4.0
//   value = 1.5

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "hil/faults/fault_builder.hpp"
#include "hil/faults/fault_spec.hpp"

namespace hilemu::hil::faults {

struct FaultSchedule {
  std::uint64_t seed = 1;  // of the noise and the probabilistic drops
  std::vector<FaultSpec> faults;
};

// The largest schedule file read.
inline constexpr std::uint64_t max_fault_schedule_bytes = std::uint64_t{1} << 20;  // 1 MiB
// The most faults a run holds at once (the session preallocates for them).
inline constexpr std::size_t max_faults = 64;

// Throws FaultError (every problem, `file:line:column: error: ...`).
FaultSchedule parse_fault_schedule(std::string_view text, const std::string& source_name, const FaultContext& context);

}  // namespace hilemu::hil::faults
