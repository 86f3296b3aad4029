#include "hil/status_frame.hpp"

#include <array>

namespace hilemu::hil {
namespace {

constexpr std::array<std::string_view, 4> state_names{"starting", "running", "degraded", "stopping"};

constexpr std::array quantities{
    StatusQuantityInfo{StatusQuantity::wakeup_latency_p99, "wakeup_latency_p99", "s", false},
    StatusQuantityInfo{StatusQuantity::wakeup_latency_max, "wakeup_latency_max", "s", false},
    StatusQuantityInfo{StatusQuantity::overrun_count, "overrun_count", "-", false},
    StatusQuantityInfo{StatusQuantity::skipped_tick_count, "skipped_tick_count", "-", false},
    StatusQuantityInfo{StatusQuantity::tick_count, "tick_count", "-", false},
    StatusQuantityInfo{StatusQuantity::bad_crc_count, "bad_crc_count", "-", false},
    StatusQuantityInfo{StatusQuantity::bad_counter_count, "bad_counter_count", "-", false},
    StatusQuantityInfo{StatusQuantity::wrong_length_count, "wrong_length_count", "-", false},
    StatusQuantityInfo{StatusQuantity::unknown_id_count, "unknown_id_count", "-", false},
    StatusQuantityInfo{StatusQuantity::inputs_in_fail_safe, "inputs_in_fail_safe", "-", false},
    StatusQuantityInfo{StatusQuantity::saturated_value_count, "saturated_value_count", "-", false},
    StatusQuantityInfo{StatusQuantity::emulator_state, "emulator_state", "-", false},
    StatusQuantityInfo{StatusQuantity::input_timeout, "input_timeout", "-", true},
    StatusQuantityInfo{StatusQuantity::input_fail_safe, "input_fail_safe", "-", true},
};

}  // namespace

std::string_view to_string(EmulatorState state) { return state_names[static_cast<std::size_t>(state)]; }

std::span<const StatusQuantityInfo> status_quantities() { return quantities; }
std::span<const std::string_view> emulator_state_names() { return state_names; }

double StatusValues::value(StatusQuantity quantity, std::uint32_t input) const noexcept {
  switch (quantity) {
    case StatusQuantity::wakeup_latency_p99:
      return timing.wakeup_latency_p99;
    case StatusQuantity::wakeup_latency_max:
      return timing.wakeup_latency_max;
    case StatusQuantity::overrun_count:
      return static_cast<double>(timing.overruns);
    case StatusQuantity::skipped_tick_count:
      return static_cast<double>(timing.skipped_ticks);
    case StatusQuantity::tick_count:
      return static_cast<double>(tick);
    case StatusQuantity::bad_crc_count:
      return static_cast<double>(bad_crc);
    case StatusQuantity::bad_counter_count:
      return static_cast<double>(bad_counter);
    case StatusQuantity::wrong_length_count:
      return static_cast<double>(wrong_length);
    case StatusQuantity::unknown_id_count:
      return static_cast<double>(unknown_id);
    case StatusQuantity::inputs_in_fail_safe:
      return static_cast<double>(inputs_in_fail_safe);
    case StatusQuantity::saturated_value_count:
      return static_cast<double>(saturated_values);
    case StatusQuantity::emulator_state:
      return static_cast<double>(state);
    case StatusQuantity::input_timeout:
      return input < input_timed_out.size() ? input_timed_out[input] : 0.0;
    case StatusQuantity::input_fail_safe:
      return input < input_in_fail_safe.size() ? input_in_fail_safe[input] : 0.0;
  }
  return 0.0;
}

}  // namespace hilemu::hil
