#include "hil/faults/fault_spec.hpp"

namespace hilemu::hil::faults {

std::string_view to_string(FaultKind kind) {
  switch (kind) {
    case FaultKind::stuck:
      return "stuck";
    case FaultKind::stuck_last:
      return "stuck_last";
    case FaultKind::offset:
      return "offset";
    case FaultKind::gain:
      return "gain";
    case FaultKind::drift:
      return "drift";
    case FaultKind::noise:
      return "noise";
    case FaultKind::quantise:
      return "quantise";
    case FaultKind::signal_delay:
      return "delay";
    case FaultKind::drop:
      return "drop";
    case FaultKind::message_delay:
      return "delay";
    case FaultKind::repeat:
      return "repeat";
    case FaultKind::freeze_counter:
      return "freeze_counter";
    case FaultKind::corrupt_crc:
      return "corrupt_crc";
    case FaultKind::wrong_length:
      return "wrong_length";
    case FaultKind::stop:
      return "stop";
    case FaultKind::error_frames:
      return "error_frames";
    case FaultKind::flood:
      return "flood";
    case FaultKind::ignore_input:
      return "ignore_input";
  }
  return "?";
}

FaultTarget target_of(FaultKind kind) {
  switch (kind) {
    case FaultKind::stuck:
    case FaultKind::stuck_last:
    case FaultKind::offset:
    case FaultKind::gain:
    case FaultKind::drift:
    case FaultKind::noise:
    case FaultKind::quantise:
    case FaultKind::signal_delay:
      return FaultTarget::signal;
    case FaultKind::error_frames:
    case FaultKind::flood:
      return FaultTarget::bus;
    case FaultKind::ignore_input:
      return FaultTarget::input;
    default:
      return FaultTarget::message;
  }
}

}  // namespace hilemu::hil::faults
