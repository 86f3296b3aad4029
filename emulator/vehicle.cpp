#include "emulator/vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "emulator/bicycle_model.hpp"
#include "emulator/two_track_model.hpp"
#include "emulator/vehicle_input_sanitizer.hpp"

namespace hilemu::emulator {

namespace {
double finite_or(double value, double fallback) { return std::isfinite(value) ? value : fallback; }
}  // namespace

VehicleInputs sanitize_inputs(const VehicleInputs& in) {
  VehicleInputs out = in;
  out.accelerator_pedal = std::clamp(finite_or(in.accelerator_pedal, 0.0), 0.0, 1.0);
  out.master_cylinder_pressure = std::max(0.0, finite_or(in.master_cylinder_pressure, 0.0));
  for (std::size_t i = 0; i < wheel::count; ++i) {
    out.esc.brake_pressure[i] = std::max(0.0, finite_or(in.esc.brake_pressure[i], 0.0));
    out.road.friction_coefficient[i] = std::clamp(finite_or(in.road.friction_coefficient[i], 0.0), 0.0, 3.0);
  }
  out.road.grade = std::clamp(finite_or(in.road.grade, 0.0), -0.6, 0.6);
  out.driver_steering_torque = finite_or(in.driver_steering_torque, 0.0);
  out.eps.assist_torque = finite_or(in.eps.assist_torque, 0.0);
  out.wind.velocity_x = std::clamp(finite_or(in.wind.velocity_x, 0.0), -100.0, 100.0);
  out.wind.velocity_y = std::clamp(finite_or(in.wind.velocity_y, 0.0), -100.0, 100.0);
  return out;
}

std::unique_ptr<VehicleModel> make_vehicle_model(const VehicleParameters& parameters, double step_size, ModelKind kind) {
  if (!(step_size >= min_step_size && step_size <= max_step_size)) {
    throw std::invalid_argument("vehicle step size " + std::to_string(step_size) + " s is outside [" +
                                std::to_string(min_step_size) + ", " + std::to_string(max_step_size) + "] s");
  }
  if (kind == ModelKind::bicycle) return std::make_unique<BicycleModel>(parameters, step_size);
  return std::make_unique<TwoTrackModel>(parameters, step_size);
}

Vehicle::Vehicle(const VehicleParameters& parameters, double step_size, std::optional<ModelKind> kind)
    : model_(make_vehicle_model(parameters, step_size, kind.value_or(parameters.model))) {}

}  // namespace hilemu::emulator
