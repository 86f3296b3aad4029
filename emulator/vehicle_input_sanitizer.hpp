#pragma once
// Inputs arrive from CAN frames and files: a NaN or an out-of-range value must never reach the
// integrator. Non-finite numbers become 0 (the steering-wheel angle keeps its previous value, handled by
// the steering system); the pedal is clamped to [0, 1] and every other input to input_limits.

#include "emulator/vehicle_inputs.hpp"

namespace hilemu::emulator {

// The bounds of what a car's inputs can be. Beyond them a value is no input (a unit mistake, a
// corrupt file) and would make the integrator diverge (a steering-wheel angle of 1e8 deg gave NaN
// states): the sanitizer clamps to them, and a file's value beyond them is refused where it is
// (hil/model_inputs.hpp gives them to the readers).
namespace input_limits {
inline constexpr double steering_wheel_angle = 6.0 * 3.14159265358979323846;  // rad, each way: three turns
inline constexpr double steering_torque = 200.0;     // N*m, at the rim or on the column, each way
inline constexpr double brake_pressure = 500e5;      // Pa: 500 bar (brake systems work below 250)
inline constexpr double friction_coefficient = 3.0;  // peak tire-road friction (racing tires reach 2)
inline constexpr double road_angle = 0.6;            // rad, grade and bank each way (a 68 % slope)
inline constexpr double wind_speed = 100.0;          // m/s, each component each way
}  // namespace input_limits

VehicleInputs sanitize_inputs(const VehicleInputs& inputs);

}  // namespace hilemu::emulator
