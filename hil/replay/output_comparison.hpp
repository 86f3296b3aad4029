#pragma once
// `hilemu replay DIR --check`: the replayed output frames against the recorded ones. Frames are
// matched tick by tick (the finish() frames as a group of their own), by bus and CAN id in the order sent;
// a matched pair whose bytes differ is `differing`, a recorded frame the replay did not send is
// `missing`, a replayed frame the recording does not have is `extra`.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dbc/database.hpp"
#include "hil/replay/replay.hpp"

namespace hilemu::hil {

struct OutputDifference {
  enum class Kind : std::uint8_t { differing, missing, extra };
  Kind kind = Kind::differing;
  std::optional<OutputRecord> recorded;
  std::optional<OutputRecord> replayed;
};

struct OutputComparison {
  std::uint64_t compared = 0;  // matched pairs
  std::uint64_t differing = 0;
  std::uint64_t missing = 0;
  std::uint64_t extra = 0;
  std::optional<OutputDifference> first;
  bool identical() const noexcept { return differing == 0 && missing == 0 && extra == 0; }
};

OutputComparison compare_outputs(const std::vector<OutputRecord>& recorded, const std::vector<OutputRecord>& replayed);

// Several lines: where (tick, simulated time, output.log line), what (message, both frames) and every
// signal decoded by name with both values, the differing ones marked.
std::string describe(const OutputDifference& difference, const dbc::Database& database,
                     const std::string& recorded_file, std::int64_t step_ns);

}  // namespace hilemu::hil
