#pragma once
// A CAN log of input frames as the model inputs it means, tick by tick: the frames go through the same
// InputMonitor and mapping a session uses (validity, CRC and alive counter, timeouts and fail-safe
// values, unit conversion), in the ticks a replay applies them (replay_input.hpp), and the inputs of
// every tick are what Session::tick would step the model with. The emulator side then runs them
// without CAN (emulator/manoeuvres/inputs_run.hpp): `hilemu scenario inputs --file drive.log`.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "emulator/manoeuvres/inputs_run.hpp"
#include "hil/input_monitor.hpp"
#include "hil/replay/replay_input.hpp"
#include "hil/replay/tick_walk.hpp"
#include "hil/session_setup.hpp"

namespace hilemu::hil {

// The inputs of each tick 0 .. input.last_tick at tick * step, one sample per tick (a skipped tick of
// a recording gets the inputs of the tick that ran after it, as the session steps it with those),
// ending one step after the last tick (the session steps once per tick). Decoded as the run takes
// them: neither the log's frames (read again a block at a time, as `hilemu replay` reads them) nor the
// inputs of its ticks (176 bytes a tick: 630 MB for an hour at 1 kHz) are held. `setup` must outlive
// the source.
class LogInputSource final : public emulator::manoeuvres::InputSource {
 public:
  LogInputSource(const Setup& setup, ReplayInput input);
  LogInputSource(const LogInputSource&) = delete;  // the walk refers to this source's input
  LogInputSource& operator=(const LogInputSource&) = delete;
  bool next(double& time, emulator::VehicleInputs& inputs) override;
  double end_time() const override;
  std::size_t samples() const override { return static_cast<std::size_t>(input_.last_tick + 1); }

 private:
  ReplayInput input_;
  double step_s_ = 0.0;
  InputMonitor monitor_;
  emulator::VehicleInputs base_;     // the session's base inputs (Session::Session)
  emulator::VehicleInputs current_;  // those of the tick walked last
  TickWalk walk_;
  std::uint64_t next_tick_ = 0;    // the tick of the next sample
  std::uint64_t walked_tick_ = 0;  // the tick walked last: samples up to it have current_
  bool walked_any_ = false;
};

// Reads a plain candump log (any frame-log format replay reads) or a recording directory with the
// DBC of `setup`, as a LogInputSource. `max_duration` (s) bounds the span of simulated time the log
// may cover (nullopt: the replay's default limit). Throws ReplayError for a log that does not read.
std::unique_ptr<LogInputSource> open_input_log(const Setup& setup, const std::filesystem::path& source,
                                               std::vector<std::string>& warnings,
                                               std::optional<double> max_duration = std::nullopt);

}  // namespace hilemu::hil
