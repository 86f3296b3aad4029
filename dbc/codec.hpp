#pragma once
// Outcomes of decoding a frame into physical values and encoding physical values into a frame.
// The codec itself lives on Signal (one value) and Message (a whole frame); these small value types
// are what it reports. Nothing here allocates, so the types are safe on the per-frame hot path.

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace hilemu::dbc {

class Message;

// Per-signal result of Message::decode.
enum class SignalState : std::uint8_t {
  valid,     // decoded
  inactive,  // multiplexed signal whose multiplexer value is not selected in this frame
  missing,   // the frame is too short to contain the signal (or the signal does not fit any frame)
};

enum class DecodeStatus : std::uint8_t {
  ok,                 // every signal decoded (or inactive by multiplexing)
  short_frame,        // frame shorter than the message: signals beyond its end are `missing`
  unknown_message,    // no message with this id in the database (Database::decode only)
  remote_frame,       // remote request: no payload to decode
  storage_too_small,  // the value or state span has fewer elements than the message has signals
};

struct DecodeResult {
  DecodeStatus status = DecodeStatus::ok;
  const Message* message = nullptr;  // the message the frame was decoded as
  std::uint32_t valid_signals = 0;   // signals with SignalState::valid
  explicit operator bool() const noexcept { return status == DecodeStatus::ok; }
};

enum class EncodeStatus : std::uint8_t {
  ok,
  out_of_range,         // outside the signal's [minimum, maximum]
  not_representable,    // raw value does not fit the signal's bits (or factor is 0)
  not_finite,           // NaN or infinity for an integer signal
  inactive_signal,      // value given for a signal the chosen multiplexer value does not select
  signal_not_in_frame,  // the signal does not fit the message (see the load warning)
  too_few_values,       // fewer values than the message has signals
};

struct EncodeOptions {
  bool check_range = true;        // refuse values outside [minimum, maximum] (unless both are 0)
  std::uint8_t fill_byte = 0x00;  // value of the bits no active signal covers (0x00 or 0xFF)
  // Signals given by their raw bits (by index; the low `length` bits), inserted as they are, in
  // place of a physical value: a value-table entry names a raw value, which the DBC's range need not
  // contain (an "Init" or "SNA" beyond [minimum, maximum] is common). A multiplexer given so selects.
  std::span<const std::optional<std::uint64_t>> raw_values;
};

struct EncodeResult {
  EncodeStatus status = EncodeStatus::ok;
  std::uint32_t signal_index = 0;  // the offending signal when status != ok
  explicit operator bool() const noexcept { return status == EncodeStatus::ok; }
};

std::string_view to_string(SignalState state);
std::string_view to_string(DecodeStatus status);
std::string_view to_string(EncodeStatus status);

}  // namespace hilemu::dbc
