#pragma once
// What the vehicle model reports after each step: a plain value type in SI units, ISO 8855 signs.
// `output_signals()` enumerates every field by name and unit, so CSV writers and CAN signal mappings
// iterate one table instead of hard-coding the list.

#include <span>
#include <string_view>

#include "emulator/wheel.hpp"

namespace hilemu::emulator {

struct VehicleOutputs {
  double time = 0.0;  // s, simulated time at the end of the last step

  // Wheels
  PerWheel<double> wheel_angular_speed{};          // rad/s, positive rolling forward
  PerWheel<double> wheel_circumferential_speed{};  // m/s, angular speed x effective rolling radius
  PerWheel<double> road_wheel_angle{};             // rad, positive left (rear wheels: 0)

  // Body motion at the centre of gravity, vehicle frame
  double vehicle_speed = 0.0;              // m/s, signed longitudinal velocity (negative reversing)
  double lateral_velocity = 0.0;           // m/s
  double yaw_rate = 0.0;                   // rad/s, positive left turn
  double longitudinal_acceleration = 0.0;  // m/s^2, dvx/dt - yaw_rate*vy (accelerometer on level ground)
  double lateral_acceleration = 0.0;       // m/s^2, dvy/dt + yaw_rate*vx
  double sideslip_angle = 0.0;             // rad, atan(vy/|vx|)
  double roll_angle = 0.0;                 // rad, positive = right side down (left turn rolls positive)
  double roll_rate = 0.0;                  // rad/s
  double pitch_angle = 0.0;                // rad, positive = nose down (braking pitches positive)
  double pitch_rate = 0.0;                 // rad/s
  PerWheel<double> suspension_travel{};    // m, wheel travel from the static position, positive = bump

  // Planar pose in the earth frame (x east/forward at reset, y left at reset)
  double position_x = 0.0;  // m
  double position_y = 0.0;  // m
  double heading = 0.0;     // rad, continuous (not wrapped)

  // Steering
  double steering_wheel_angle = 0.0;  // rad
  double steering_wheel_rate = 0.0;   // rad/s
  double column_torque = 0.0;         // N·m, torsion-bar torque (torque sensor), positive = driver steers left
  double self_aligning_torque = 0.0;  // N·m, sum of front tire aligning torques about the kingpins,
                                      //      positive when it turns the wheels to the right
  double assist_torque = 0.0;         // N·m, EPS assist acting on the column (built-in or requested)

  // Tires (wheel frame: x along the wheel heading, y to its left)
  PerWheel<double> tire_longitudinal_force{};  // N
  PerWheel<double> tire_lateral_force{};       // N
  PerWheel<double> tire_vertical_force{};      // N, never negative (0 = wheel lifted)
  PerWheel<double> slip_angle{};               // rad, positive produces positive lateral force
  PerWheel<double> slip_ratio{};               // -, (omega*R - vx_wheel)/|vx_wheel| (transient), positive driving
  PerWheel<double> camber{};  // rad, the wheel's inclination to the road normal, ISO: positive leans its top right

  // Brakes and powertrain
  PerWheel<double> brake_pressure{};  // Pa, wheel-cylinder pressure applied
  PerWheel<double> brake_torque{};    // N·m, magnitude of the friction torque the brake exerts now
  PerWheel<double> drive_torque{};    // N·m, driveshaft torque at each wheel (negative = engine braking)
  int gear = 0;                       // -1 reverse, 0 neutral/park, 1.. forward gear (EV: 1)
  double engine_speed = 0.0;          // rad/s, engine or motor speed

  // Aerodynamics (vehicle frame, from the air-relative velocity: wind and motion)
  double aerodynamic_force_longitudinal = 0.0;  // N, negative = drag
  double aerodynamic_force_lateral = 0.0;       // N, side force, positive left
};

// One named output signal: `value(outputs)` reads it as double (the gear too).
struct OutputSignal {
  std::string_view name;  // e.g. "tire_vertical_force_front_left"
  std::string_view unit;  // SI unit, e.g. "N", "rad/s", "-"
  double (*value)(const VehicleOutputs&);
};

// Every field of VehicleOutputs, per-wheel arrays expanded as <field>_<wheel>, in declaration order.
std::span<const OutputSignal> output_signals();

}  // namespace hilemu::emulator
