#pragma once
// The one validating builder of a fault, for the schedule file and for live commands alike: checks
// every key (unknown ones with the closest known), the kind, the target against the mapping (a
// message or signal hilemu sends, an input it receives, a bus; unknown names with the closest
// names), the parameters (ranges, units) and the timing, and resolves it into a FaultSpec. Every
// error names where it stands (file:line:column, or the JSON key). Set-up and command time only: it
// allocates; the session never calls it per tick.

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "common/error.hpp"
#include "dbc/database.hpp"
#include "hil/faults/fault_fields.hpp"
#include "hil/faults/fault_spec.hpp"
#include "hil/signal_mapping.hpp"

namespace hilemu::hil::faults {

// A fault, or a schedule, that cannot be used: exit status 2. The message holds one line per
// problem, each `where: error: what`.
class FaultError : public Error {
 public:
  explicit FaultError(const std::vector<std::string>& errors);
  const std::vector<std::string>& errors() const noexcept { return errors_; }

 private:
  std::vector<std::string> errors_;
};

// Limits that keep what a fault preallocates bounded.
inline constexpr double max_fault_rate = 100'000.0;             // frames per second (error_frames, flood)
inline constexpr std::uint64_t max_fault_delay_ticks = 60'000;  // delay, in ticks
inline constexpr double max_fault_time_s = 1e7;                 // start, end, duration

struct FaultContext {
  const SignalMapping& mapping;
  const dbc::Database& database;
  std::chrono::nanoseconds step;
};

// Throws FaultError listing every problem of the fault.
FaultSpec build_fault(const FaultFields& fields, const FaultContext& context);

}  // namespace hilemu::hil::faults
