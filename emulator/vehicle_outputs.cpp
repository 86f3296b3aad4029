#include "emulator/vehicle_outputs.hpp"

#include <array>

namespace hilemu::emulator {
namespace {

template <auto member>
double scalar(const VehicleOutputs& outputs) {
  return static_cast<double>(outputs.*member);
}

template <auto member, std::size_t index>
double per_wheel(const VehicleOutputs& outputs) {
  return (outputs.*member)[index];
}

#define HILEMU_SCALAR(field, unit) \
  OutputSignal { #field, unit, &scalar < &VehicleOutputs::field> }
#define HILEMU_PER_WHEEL(field, unit)                                                                               \
  OutputSignal{#field "_front_left", unit, &per_wheel<&VehicleOutputs::field, wheel::front_left>},                  \
      OutputSignal{#field "_front_right", unit, &per_wheel<&VehicleOutputs::field, wheel::front_right>},            \
      OutputSignal{#field "_rear_left", unit, &per_wheel<&VehicleOutputs::field, wheel::rear_left>}, OutputSignal { \
#field "_rear_right", unit, &per_wheel < &VehicleOutputs::field, wheel::rear_right>                             \
  }

constexpr std::array signals{
    HILEMU_SCALAR(time, "s"),
    HILEMU_PER_WHEEL(wheel_angular_speed, "rad/s"),
    HILEMU_PER_WHEEL(wheel_circumferential_speed, "m/s"),
    HILEMU_PER_WHEEL(road_wheel_angle, "rad"),
    HILEMU_SCALAR(vehicle_speed, "m/s"),
    HILEMU_SCALAR(lateral_velocity, "m/s"),
    HILEMU_SCALAR(yaw_rate, "rad/s"),
    HILEMU_SCALAR(longitudinal_acceleration, "m/s^2"),
    HILEMU_SCALAR(lateral_acceleration, "m/s^2"),
    HILEMU_SCALAR(sideslip_angle, "rad"),
    HILEMU_SCALAR(roll_angle, "rad"),
    HILEMU_SCALAR(roll_rate, "rad/s"),
    HILEMU_SCALAR(pitch_angle, "rad"),
    HILEMU_SCALAR(pitch_rate, "rad/s"),
    HILEMU_PER_WHEEL(suspension_travel, "m"),
    HILEMU_SCALAR(position_x, "m"),
    HILEMU_SCALAR(position_y, "m"),
    HILEMU_SCALAR(heading, "rad"),
    HILEMU_SCALAR(steering_wheel_angle, "rad"),
    HILEMU_SCALAR(steering_wheel_rate, "rad/s"),
    HILEMU_SCALAR(column_torque, "N*m"),
    HILEMU_SCALAR(self_aligning_torque, "N*m"),
    HILEMU_SCALAR(assist_torque, "N*m"),
    HILEMU_PER_WHEEL(tire_longitudinal_force, "N"),
    HILEMU_PER_WHEEL(tire_lateral_force, "N"),
    HILEMU_PER_WHEEL(tire_vertical_force, "N"),
    HILEMU_PER_WHEEL(slip_angle, "rad"),
    HILEMU_PER_WHEEL(slip_ratio, "-"),
    HILEMU_PER_WHEEL(camber, "rad"),
    HILEMU_PER_WHEEL(brake_pressure, "Pa"),
    HILEMU_PER_WHEEL(brake_torque, "N*m"),
    HILEMU_PER_WHEEL(drive_torque, "N*m"),
    HILEMU_SCALAR(gear, "-"),
    HILEMU_SCALAR(engine_speed, "rad/s"),
    HILEMU_SCALAR(aerodynamic_force_longitudinal, "N"),
    HILEMU_SCALAR(aerodynamic_force_lateral, "N"),
};

#undef HILEMU_SCALAR
#undef HILEMU_PER_WHEEL

}  // namespace

std::span<const OutputSignal> output_signals() { return signals; }

}  // namespace hilemu::emulator
