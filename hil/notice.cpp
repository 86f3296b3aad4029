#include "hil/notice.hpp"

#include <fmt/format.h>

#include "can/candump_format.hpp"
#include "hil/signal_mapping.hpp"

namespace hilemu::hil {

std::string_view to_string(NoticeKind kind) {
  switch (kind) {
    case NoticeKind::bad_crc:
      return "bad CRC";
    case NoticeKind::repeated_counter:
      return "repeated alive counter";
    case NoticeKind::skipped_counter:
      return "skipped alive counter";
    case NoticeKind::wrong_length:
      return "wrong length";
    case NoticeKind::unknown_id:
      return "unknown id";
    case NoticeKind::output_id_received:
      return "frame with an id the emulator sends";
    case NoticeKind::value_out_of_range:
      return "received value out of range";
    case NoticeKind::invalid_value:
      return "received value without a mapped choice";
    case NoticeKind::input_received:
      return "input received";
    case NoticeKind::input_timed_out:
      return "input timed out";
    case NoticeKind::output_saturated:
      return "output saturated";
    case NoticeKind::output_not_finite:
      return "output not finite";
  }
  return "?";
}

bool is_receive_error(NoticeKind kind) {
  return kind == NoticeKind::bad_crc || kind == NoticeKind::repeated_counter || kind == NoticeKind::skipped_counter ||
         kind == NoticeKind::wrong_length || kind == NoticeKind::unknown_id;
}

std::string describe(const Notice& notice, const SignalMapping& mapping) {
  const InputMapping* input = notice.input >= 0 && static_cast<std::size_t>(notice.input) < mapping.inputs.size()
                                  ? &mapping.inputs[notice.input]
                                  : nullptr;
  const OutputMapping* output = notice.output >= 0 && static_cast<std::size_t>(notice.output) < mapping.outputs.size()
                                    ? &mapping.outputs[notice.output]
                                    : nullptr;
  const std::string frame = can::format_cansend_frame(notice.frame);
  const std::string who = input    ? fmt::format("{} (0x{:X})", input->name, input->message->id())
                          : output ? fmt::format("{} (0x{:X})", output->name, output->message->id())
                                   : fmt::format("0x{:X}", notice.frame.id);
  const auto signal_name = [&](const dbc::Message* message) -> std::string {
    if (message == nullptr || notice.signal_index >= message->signals().size()) return "?";
    return message->signals()[notice.signal_index].name();
  };
  switch (notice.kind) {
    case NoticeKind::bad_crc:
      return fmt::format("{}: bad CRC 0x{:02X}, expected 0x{:02X}: frame {} not applied", who, notice.actual,
                         notice.expected, frame);
    case NoticeKind::repeated_counter:
      return fmt::format("{}: alive counter {} repeated (expected {}): frame {} not applied", who, notice.actual,
                         notice.expected, frame);
    case NoticeKind::skipped_counter:
      return fmt::format("{}: alive counter jumped to {} (expected {}): frames were lost; frame {} not applied", who,
                         notice.actual, notice.expected, frame);
    case NoticeKind::wrong_length:
      return fmt::format("{}: {} bytes{}, expected {}: frame {} not applied", who, notice.actual,
                         notice.frame.remote ? " (remote frame)" : "", notice.expected, frame);
    case NoticeKind::unknown_id:
      return fmt::format("frame {}: id 0x{:X} is not in the database; ignored", frame, notice.frame.id);
    case NoticeKind::output_id_received:
      return fmt::format("frame {}: another node sends {}, which this emulator sends too", frame, who);
    case NoticeKind::value_out_of_range:
      return fmt::format("{}: {} = {:g} is outside the signal's range; limited", who,
                         signal_name(input ? input->message : nullptr), notice.value);
    case NoticeKind::invalid_value:
      return fmt::format("{}: {} raw value {} has no mapped choice; previous value kept", who,
                         signal_name(input ? input->message : nullptr), notice.actual);
    case NoticeKind::input_received:
      return fmt::format("{}: receiving (tick {})", who, notice.tick);
    case NoticeKind::input_timed_out:
      return fmt::format("{}: no valid frame for {:g} ms: fail-safe values from tick {}", who,
                         input ? static_cast<double>(input->timeout.count()) / 1e6 : 0.0, notice.tick);
    case NoticeKind::output_saturated:
      return fmt::format("{}: {} = {:g} is outside the signal's range; sent saturated", who,
                         signal_name(output ? output->message : nullptr), notice.value);
    case NoticeKind::output_not_finite:
      return fmt::format("{}: {} is not finite; sent its start value", who,
                         signal_name(output ? output->message : nullptr));
  }
  return "?";
}

}  // namespace hilemu::hil
