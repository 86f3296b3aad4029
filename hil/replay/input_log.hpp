#pragma once
// A CAN log of input frames as the model inputs it means, tick by tick: the frames go through the same
// InputMonitor and mapping a session uses (validity, CRC and alive counter, timeouts and fail-safe
// values, unit conversion), in the ticks a replay applies them (replay_input.hpp), and the inputs of
// every tick are what Session::tick would step the model with. The emulator side then runs them
// without CAN (emulator/manoeuvres/inputs_run.hpp): `hilemu scenario inputs --file drive.log`.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "emulator/manoeuvres/inputs_run.hpp"
#include "hil/replay/replay_input.hpp"
#include "hil/session_setup.hpp"

namespace hilemu::hil {

// The inputs of each tick 0 .. input.last_tick at tick * step (a skipped tick of a recording gets the
// inputs of the tick that ran after it, as the session steps it with those), ending one step after
// the last tick (the session steps once per tick).
emulator::manoeuvres::InputSeries decode_input_frames(const Setup& setup, const ReplayInput& input);

// Reads a plain candump log (any frame-log format replay reads) or a recording directory with the
// DBC of `setup`, then decode_input_frames. `max_duration` (s) bounds the span of simulated time the
// log may cover, and with it the memory of the inputs (nullopt: the replay's default limit). Throws
// ReplayError for a log that does not read.
emulator::manoeuvres::InputSeries read_input_log(const Setup& setup, const std::filesystem::path& source,
                                                 std::vector<std::string>& warnings,
                                                 std::optional<double> max_duration = std::nullopt);

}  // namespace hilemu::hil
