#pragma once
// The model's inputs by name, as a mapping file refers to them ("steering_wheel_angle",
// "esc.brake_pressure_front_left", ...): one table, like emulator::output_signals() for the outputs,
// so the mapping loader, its error messages and the docs all read the same list.

#include <limits>
#include <span>
#include <string_view>

#include "emulator/vehicle_inputs.hpp"

namespace hilemu::hil {

enum class InputKind : std::uint8_t {
  number,  // a physical value in `unit`
  flag,    // 0 = false, anything else = true
  choice,  // one of `choices` (the value is its index)
};

struct ModelInput {
  std::string_view name;
  std::string_view unit;  // SI, spelled as in emulator::output_signals() ("-" = dimensionless)
  InputKind kind = InputKind::number;
  std::span<const std::string_view> choices;  // choice inputs: the names, value = index
  void (*apply)(emulator::VehicleInputs& inputs, double value) = nullptr;
  std::string_view description;
  // Numbers: what the input can be (emulator::input_limits; the sanitizer clamps to it). A file's
  // value beyond is refused at its cell: a unit mistake, not a drive.
  double minimum = -std::numeric_limits<double>::infinity();
  double maximum = std::numeric_limits<double>::infinity();
};

std::span<const ModelInput> model_inputs();
const ModelInput* find_model_input(std::string_view name);

}  // namespace hilemu::hil
