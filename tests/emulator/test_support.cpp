#include "tests/emulator/test_support.hpp"

#include <algorithm>

#include "emulator/bicycle_model.hpp"

namespace hilemu::emulator::testing {

VehicleParameters preset(const std::string& name) {
  return load_vehicle_parameters(std::string{HILEMU_SOURCE_DIR} + "/emulator/presets/" + name + ".toml");
}

double hold_speed_pedal(const VehicleOutputs& outputs, double target) {
  return std::clamp(0.05 + 1.5 * (target - outputs.vehicle_speed), 0.0, 1.0);
}

double understeer_gradient(const VehicleParameters& parameters) {
  const BicycleConstants c = bicycle_constants(parameters);
  const double wheelbase = c.front + c.rear;
  return c.mass / wheelbase * (c.rear / (2.0 * c.cornering_front) - c.front / (2.0 * c.cornering_rear));
}

}  // namespace hilemu::emulator::testing
