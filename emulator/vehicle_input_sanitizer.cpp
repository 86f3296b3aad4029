#include "emulator/vehicle_input_sanitizer.hpp"

#include <algorithm>
#include <cmath>

namespace hilemu::emulator {

namespace {
double finite_or(double value, double fallback) { return std::isfinite(value) ? value : fallback; }
}  // namespace

VehicleInputs sanitize_inputs(const VehicleInputs& in) {
  namespace limits = input_limits;
  VehicleInputs out = in;
  if (std::isfinite(in.steering_wheel_angle)) {  // else the steering system keeps the angle it has
    out.steering_wheel_angle =
        std::clamp(in.steering_wheel_angle, -limits::steering_wheel_angle, limits::steering_wheel_angle);
  }
  out.accelerator_pedal = std::clamp(finite_or(in.accelerator_pedal, 0.0), 0.0, 1.0);
  out.master_cylinder_pressure = std::clamp(finite_or(in.master_cylinder_pressure, 0.0), 0.0, limits::brake_pressure);
  for (std::size_t i = 0; i < wheel::count; ++i) {
    out.esc.brake_pressure[i] = std::clamp(finite_or(in.esc.brake_pressure[i], 0.0), 0.0, limits::brake_pressure);
    out.road.friction_coefficient[i] =
        std::clamp(finite_or(in.road.friction_coefficient[i], 0.0), 0.0, limits::friction_coefficient);
  }
  out.road.grade = std::clamp(finite_or(in.road.grade, 0.0), -limits::road_angle, limits::road_angle);
  out.road.bank = std::clamp(finite_or(in.road.bank, 0.0), -limits::road_angle, limits::road_angle);
  out.driver_steering_torque =
      std::clamp(finite_or(in.driver_steering_torque, 0.0), -limits::steering_torque, limits::steering_torque);
  out.eps.assist_torque =
      std::clamp(finite_or(in.eps.assist_torque, 0.0), -limits::steering_torque, limits::steering_torque);
  out.wind.velocity_x = std::clamp(finite_or(in.wind.velocity_x, 0.0), -limits::wind_speed, limits::wind_speed);
  out.wind.velocity_y = std::clamp(finite_or(in.wind.velocity_y, 0.0), -limits::wind_speed, limits::wind_speed);
  return out;
}

}  // namespace hilemu::emulator
