#pragma once
// One fault, resolved against the mapping: what it does (kind and parameters), to what (an output
// signal or message, a bus, an input message, by index) and when (ticks). Format-neutral: the TOML
// schedule (fault_schedule.hpp) and a live command's JSON (fault_json.hpp) both become this through
// the one validating builder (fault_builder.hpp), so a fault means the same from either.
//
// A fault acts in the ticks [start, end): start = round(start_s / step), end = round(end_s / step)
// or start + round(duration_s / step); no end: until the run ends. Docs: docs/faults.md.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "can/timed_frame.hpp"

namespace hilemu::hil::faults {

enum class FaultKind : std::uint8_t {
  // on an output signal's physical value (DBC unit), before encoding: counter and CRC stay valid
  stuck,
  stuck_last,
  offset,
  gain,
  drift,
  noise,
  quantise,
  signal_delay,
  // on an output message's frames, after encoding
  drop,
  message_delay,
  repeat,
  freeze_counter,
  corrupt_crc,
  wrong_length,
  stop,
  // frames of their own on a bus
  error_frames,
  flood,
  // on received frames, before the input monitor
  ignore_input,
};

enum class FaultTarget : std::uint8_t { signal, message, bus, input };

enum class DropMode : std::uint8_t { all, every, burst, probability };

// The name of a kind as the schedule writes it ("stuck", "delay" for both delays, ...).
std::string_view to_string(FaultKind kind);
FaultTarget target_of(FaultKind kind);

struct FaultSpec {
  std::string name;  // unique among the faults of a run; "" in a live command: the session names it
  FaultKind kind = FaultKind::stuck;
  std::string target;  // as given: "YAW_ACCEL.YawRate", "YAW_ACCEL", "vehicle"
  std::string where;   // where it was given ("faults.toml:3:1", "fault.inject"), for messages

  // Ticks. Absent start (live commands only): the tick the command takes effect. end_tick and
  // duration_ticks exclude each other; neither: until the end of the run.
  std::optional<std::uint64_t> start_tick;
  std::optional<std::uint64_t> end_tick;  // exclusive
  std::optional<std::uint64_t> duration_ticks;

  // The target, resolved.
  std::uint32_t output = 0;        // signal and message faults: index into SignalMapping::outputs
  std::uint32_t signal_index = 0;  // signal faults: in the message's signals()
  std::uint32_t input = 0;         // ignore_input: index into SignalMapping::inputs
  can::Channel bus = 0;            // bus faults; the output's or input's bus otherwise

  // Parameters (which ones a kind reads: fault_builder.cpp and docs/faults.md).
  double value = 0.0;       // stuck, offset: DBC unit; gain: factor; drift: unit/s; noise: standard deviation;
                            // quantise: step
  std::uint64_t ticks = 0;  // delays
  DropMode drop = DropMode::all;
  std::uint64_t count = 0;  // drop every N / burst of N
  double probability = 0.0;
  std::uint8_t length = 0;       // wrong_length: bytes
  std::int64_t interval_ns = 0;  // error_frames, flood: 1 / rate
  double rate = 0.0;             // frames per second, as given
  std::uint32_t id = 0;          // flood: the identifier; error_frames: the error class bits
  bool extended = false;         // flood: a 29-bit identifier
};

}  // namespace hilemu::hil::faults
