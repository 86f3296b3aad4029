#include "dbc/codec.hpp"

namespace hilemu::dbc {

std::string_view to_string(SignalState state) {
  switch (state) {
    case SignalState::valid:
      return "valid";
    case SignalState::inactive:
      return "inactive";
    case SignalState::missing:
      return "missing";
  }
  return "unknown";
}

std::string_view to_string(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::ok:
      return "ok";
    case DecodeStatus::short_frame:
      return "frame shorter than the message";
    case DecodeStatus::unknown_message:
      return "no message with this id";
    case DecodeStatus::remote_frame:
      return "remote frame (no data)";
    case DecodeStatus::storage_too_small:
      return "value storage smaller than the message's signal count";
  }
  return "unknown";
}

std::string_view to_string(EncodeStatus status) {
  switch (status) {
    case EncodeStatus::ok:
      return "ok";
    case EncodeStatus::out_of_range:
      return "value outside the signal's range";
    case EncodeStatus::not_representable:
      return "value not representable in the signal's bits";
    case EncodeStatus::not_finite:
      return "value is not a finite number";
    case EncodeStatus::inactive_signal:
      return "signal not selected by the multiplexer value";
    case EncodeStatus::signal_not_in_frame:
      return "signal does not fit the message";
    case EncodeStatus::too_few_values:
      return "fewer values than signals";
  }
  return "unknown";
}

}  // namespace hilemu::dbc
