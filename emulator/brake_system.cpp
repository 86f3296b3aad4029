#include "emulator/brake_system.hpp"

#include <cmath>

#include "emulator/portable_math.hpp"

namespace hilemu::emulator {
namespace {
double sanitized_pressure(double pressure, double max_pressure) {
  return std::isfinite(pressure) ? std::clamp(pressure, 0.0, max_pressure) : 0.0;
}
}  // namespace

BrakeSystem::BrakeSystem(const BrakeParameters& parameters, double step_size) : parameters_(parameters) {
  gain_ = {parameters.torque_per_pressure_front, parameters.torque_per_pressure_front,
           parameters.torque_per_pressure_rear, parameters.torque_per_pressure_rear};
  smoothing_ = parameters.hydraulic_time_constant > 0.0
                   ? 1.0 - portable::exp(-step_size / parameters.hydraulic_time_constant)
                   : 1.0;
}

void BrakeSystem::reset() { pressure_ = {}; }

void BrakeSystem::update(const VehicleInputs& inputs) {
  const double driver = sanitized_pressure(inputs.master_cylinder_pressure, parameters_.max_pressure);
  for (std::size_t i = 0; i < wheel::count; ++i) {
    // ESC active: its per-wheel request replaces the driver's pressure (see vehicle_inputs.hpp).
    const double target =
        inputs.esc.active ? sanitized_pressure(inputs.esc.brake_pressure[i], parameters_.max_pressure) : driver;
    pressure_[i] += smoothing_ * (target - pressure_[i]);
  }
}

}  // namespace hilemu::emulator
