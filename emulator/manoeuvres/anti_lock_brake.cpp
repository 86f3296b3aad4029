#include "emulator/manoeuvres/anti_lock_brake.hpp"

#include <algorithm>
#include <cmath>

#include "emulator/tires/tire_registry.hpp"

namespace hilemu::emulator::manoeuvres {

AntiLockBrake::AntiLockBrake(const VehicleParameters& parameters, const AntiLockSettings& settings)
    : settings_(settings),
      torque_per_pressure_{parameters.brakes.torque_per_pressure_front, parameters.brakes.torque_per_pressure_front,
                           parameters.brakes.torque_per_pressure_rear, parameters.brakes.torque_per_pressure_rear},
      radius_(parameters.wheels.radius),
      max_pressure_(parameters.brakes.max_pressure) {
  peak_slip_ = make_tire_model(parameters.tires)->peak_slip();
}

EscRequest AntiLockBrake::update(double master_cylinder_pressure, const VehicleOutputs& outputs,
                                 const RoadConditions& road) {
  EscRequest request;
  if (!(master_cylinder_pressure > 0.0) || outputs.vehicle_speed < settings_.minimum_speed) {
    released_ = {};
    return request;
  }
  request.active = true;
  for (std::size_t i = 0; i < wheel::count; ++i) {
    if (std::isfinite(peak_slip_)) {
      const double peak = peak_slip_ * road.friction_coefficient[i];
      const double slip = -outputs.slip_ratio[i];  // braking slip, positive
      released_[i] = released_[i] ? slip > 0.5 * peak : slip > 2.0 * peak;
    }
    const double friction_torque =
        settings_.utilisation * road.friction_coefficient[i] * outputs.tire_vertical_force[i] * radius_;
    const double cap = torque_per_pressure_[i] > 0.0 ? friction_torque / torque_per_pressure_[i] : max_pressure_;
    request.brake_pressure[i] = released_[i] ? 0.0 : std::min(master_cylinder_pressure, cap);
  }
  if (settings_.rear_select_low) {
    const double low = std::min(request.brake_pressure[wheel::rear_left], request.brake_pressure[wheel::rear_right]);
    request.brake_pressure[wheel::rear_left] = request.brake_pressure[wheel::rear_right] = low;
  }
  return request;
}

}  // namespace hilemu::emulator::manoeuvres
