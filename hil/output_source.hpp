#pragma once
// Where the value of an output signal comes from: a model output (any name of
// emulator::output_signals(), e.g. "yaw_rate"), a quantity derived from the outputs that DBCs need
// but the model does not report as such ("driving_direction"), or a status quantity
// ("status.bad_crc_count", "status.input_timeout.DRIVER_STEERING", "status.bus_frames_sent.sensor";
// see status_frame.hpp).
// Resolved by name once at setup; read per frame through a switch (no allocation, no lookup).

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "emulator/vehicle_outputs.hpp"
#include "hil/status_frame.hpp"

namespace hilemu::hil {

enum class SourceKind : std::uint8_t { model_output, derived, status };

enum class DerivedQuantity : std::uint8_t {
  // standstill / forward / reverse from the signed vehicle speed and the mapping's standstill speed
  driving_direction,
};

struct OutputSource {
  SourceKind kind = SourceKind::model_output;
  std::uint32_t index = 0;  // into output_signals(), DerivedQuantity or StatusQuantity
  std::uint32_t input = 0;  // per-input status quantities: the input's index; per-bus ones: the bus's
};

// The names status quantities per input or per bus are qualified with: the mapping's input
// messages (status.input_timeout.DRIVER_STEERING) and buses (status.bus_frames_sent.sensor).
struct SourceNames {
  std::vector<std::string> inputs;
  std::vector<std::string> buses;
};

struct SourceContext {
  const emulator::VehicleOutputs& outputs;
  const StatusValues& status;
  double standstill_speed;  // m/s
};

// Resolves `name`.
std::optional<OutputSource> find_output_source(std::string_view name, const SourceNames& names);
// Every valid name, for suggestions.
std::vector<std::string> output_source_names(const SourceNames& names);
std::string_view unit_of(const OutputSource& source);
// The value names of a choice source (driving_direction, status.emulator_state), else empty.
std::span<const std::string_view> choices_of(const OutputSource& source);

double read_source(const OutputSource& source, const SourceContext& context) noexcept;

}  // namespace hilemu::hil
