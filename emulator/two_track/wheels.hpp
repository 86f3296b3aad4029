#pragma once
// Wheel spin of the two-track model (docs/model.md section 8, seed 000 eqs. 16-17, seed 002 eqs. 2.6-2.7):
// the external torque on each wheel (sticking brake, rolling resistance, the tire force at the radius),
// then the driveline couples the driven wheels (seed 002 eq. 2.7 generalised to open differentials: the
// driveline inertia resists only the share-weighted speed); a limited-slip or locked axle differential
// (emulator/differential.hpp) then moves torque between the wheels of its axle.

#include <algorithm>

#include "emulator/brake_system.hpp"
#include "emulator/differential.hpp"
#include "emulator/powertrain.hpp"
#include "emulator/tires/tire_carcass.hpp"
#include "emulator/two_track/constants.hpp"

namespace hilemu::emulator::two_track {

inline constexpr double rolling_resistance_smoothing = 1.0;  // rad/s, sign regularisation of rolling resistance

struct WheelRates {
  PerWheel<double> wheel_acceleration;  // rad/s^2
  PerWheel<double> brake_deflection;    // rad/s, rate of each brake's hold deflection
  PerWheel<double> brake_torque;        // N·m, acting on the wheel
  double shaft;                         // N·m, driveline torque before the shares
};

// `coupling`: 1/(1 + J_d*sum(share_i^2/J_i)), constant over a step.
inline WheelRates wheel_rates(const Constants& c, const StageContext& context, const DriveCommand& drive,
                              double coupling, const Differentials& differentials, const PerWheel<double>& wheel_speed,
                              const PerWheel<double>& brake_deflection, const PerWheel<double>& load,
                              const PerWheel<ContactForce>& force) {
  using namespace wheel;
  WheelRates rates;
  PerWheel<double> external;
  for (std::size_t i = 0; i < wheel::count; ++i) {
    const double omega = wheel_speed[i];
    rates.brake_torque[i] =
        brake_torque(brake_deflection[i], omega, context.capacity[i], c.hold_stiffness, c.hold_damping);
    rates.brake_deflection[i] =
        brake_deflection_rate(brake_deflection[i], omega, context.capacity[i], c.hold_stiffness);
    // Rolling resistance opposes the rotation; its sign is regularised linearly near standstill.
    const double direction = std::clamp(omega * (1.0 / rolling_resistance_smoothing), -1.0, 1.0);
    const double rolling = -c.rolling_resistance * load[i] * c.radius * direction;
    // seed 000 eqs. (16)-(17) with the tire force opposing the rotation: I*domega = T_drive - T_brake - Fx*R
    external[i] = rates.brake_torque[i] + rolling - force[i].longitudinal * c.radius;
  }
  const PerWheel<double>& share = drive.share;
  const double weighted = (share[front_left] * external[front_left] * c.inverse_wheel_inertia[front_left] +
                           share[front_right] * external[front_right] * c.inverse_wheel_inertia[front_right]) +
                          (share[rear_left] * external[rear_left] * c.inverse_wheel_inertia[rear_left] +
                           share[rear_right] * external[rear_right] * c.inverse_wheel_inertia[rear_right]);
  rates.shaft = (drive.wheel_torque - drive.driveline_inertia * weighted) * coupling;
  if (differentials.all_open()) {  // skipped entirely: open cars stay bit-identical
    for (std::size_t i = 0; i < wheel::count; ++i) {
      rates.wheel_acceleration[i] = (share[i] * rates.shaft + external[i]) * c.inverse_wheel_inertia[i];
    }
    return rates;
  }
  // Limited-slip / locked axles: the differential moves torque between the wheels of its axle.
  PerWheel<double> torque, drive_torque;
  for (std::size_t i = 0; i < wheel::count; ++i) {
    drive_torque[i] = share[i] * rates.shaft;
    torque[i] = drive_torque[i] + external[i];
  }
  differentials.couple(wheel_speed, drive_torque, c.inverse_wheel_inertia, torque);
  for (std::size_t i = 0; i < wheel::count; ++i) rates.wheel_acceleration[i] = torque[i] * c.inverse_wheel_inertia[i];
  return rates;
}

}  // namespace hilemu::emulator::two_track
