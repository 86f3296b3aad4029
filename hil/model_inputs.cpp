#include "hil/model_inputs.hpp"

#include <array>

#include "emulator/vehicle_input_sanitizer.hpp"

namespace hilemu::hil {
namespace {

using emulator::VehicleInputs;
namespace wheel = emulator::wheel;
namespace limits = emulator::input_limits;

constexpr std::array<std::string_view, 4> direction_names{"park", "reverse", "neutral", "drive"};
constexpr std::array<std::string_view, 2> steering_mode_names{"wheel_angle", "driver_torque"};

template <std::size_t index>
void brake_pressure(VehicleInputs& inputs, double value) {
  inputs.esc.brake_pressure[index] = value;
}

template <std::size_t index>
void friction(VehicleInputs& inputs, double value) {
  inputs.road.friction_coefficient[index] = value;
}

const std::array inputs{
    ModelInput{"steering_wheel_angle",
               "rad",
               InputKind::number,
               {},
               [](VehicleInputs& in, double v) { in.steering_wheel_angle = v; },
               "steering-wheel angle imposed by the driver (wheel_angle mode), positive left",
               -limits::steering_wheel_angle,
               limits::steering_wheel_angle},
    ModelInput{"driver_steering_torque",
               "N*m",
               InputKind::number,
               {},
               [](VehicleInputs& in, double v) { in.driver_steering_torque = v; },
               "torque the driver applies to the rim (driver_torque mode), positive left",
               -limits::steering_torque,
               limits::steering_torque},
    ModelInput{"steering_mode", "-", InputKind::choice, steering_mode_names,
               [](VehicleInputs& in, double v) {
                 in.steering_mode =
                     v >= 0.5 ? emulator::SteeringInputMode::driver_torque : emulator::SteeringInputMode::wheel_angle;
               },
               "whether the driver imposes the angle or the torque"},
    ModelInput{"accelerator_pedal",
               "-",
               InputKind::number,
               {},
               [](VehicleInputs& in, double v) { in.accelerator_pedal = v; },
               "accelerator pedal, 0..1",
               0.0,
               1.0},
    ModelInput{"master_cylinder_pressure",
               "Pa",
               InputKind::number,
               {},
               [](VehicleInputs& in, double v) { in.master_cylinder_pressure = v; },
               "brake master-cylinder pressure from the driver",
               0.0,
               limits::brake_pressure},
    ModelInput{"direction", "-", InputKind::choice, direction_names,
               [](VehicleInputs& in, double v) {
                 const int index = static_cast<int>(v);
                 in.direction = index == 0   ? emulator::DirectionRequest::park
                                : index == 1 ? emulator::DirectionRequest::reverse
                                : index == 2 ? emulator::DirectionRequest::neutral
                                             : emulator::DirectionRequest::drive;
               },
               "gear selector position"},
    ModelInput{"esc.active",
               "-",
               InputKind::flag,
               {},
               [](VehicleInputs& in, double v) { in.esc.active = v != 0.0; },
               "the ESC requests wheel pressures (they replace the driver's pressure while set)"},
    ModelInput{"esc.brake_pressure_front_left",
               "Pa",
               InputKind::number,
               {},
               &brake_pressure<wheel::front_left>,
               "ESC target wheel-cylinder pressure",
               0.0,
               limits::brake_pressure},
    ModelInput{"esc.brake_pressure_front_right",
               "Pa",
               InputKind::number,
               {},
               &brake_pressure<wheel::front_right>,
               "ESC target wheel-cylinder pressure",
               0.0,
               limits::brake_pressure},
    ModelInput{"esc.brake_pressure_rear_left",
               "Pa",
               InputKind::number,
               {},
               &brake_pressure<wheel::rear_left>,
               "ESC target wheel-cylinder pressure",
               0.0,
               limits::brake_pressure},
    ModelInput{"esc.brake_pressure_rear_right",
               "Pa",
               InputKind::number,
               {},
               &brake_pressure<wheel::rear_right>,
               "ESC target wheel-cylinder pressure",
               0.0,
               limits::brake_pressure},
    ModelInput{"eps.active",
               "-",
               InputKind::flag,
               {},
               [](VehicleInputs& in, double v) { in.eps.active = v != 0.0; },
               "the EPS requests the assist torque (replaces the built-in assist while set)"},
    ModelInput{"eps.assist_torque",
               "N*m",
               InputKind::number,
               {},
               [](VehicleInputs& in, double v) { in.eps.assist_torque = v; },
               "EPS assist torque on the column, positive left",
               -limits::steering_torque,
               limits::steering_torque},
    ModelInput{"road.friction_coefficient",
               "-",
               InputKind::number,
               {},
               [](VehicleInputs& in, double v) {
                 in.road.friction_coefficient = {v, v, v, v};
               },
               "peak tire-road friction, all four wheels",
               0.0,
               limits::friction_coefficient},
    ModelInput{"road.friction_coefficient_front_left",
               "-",
               InputKind::number,
               {},
               &friction<wheel::front_left>,
               "peak tire-road friction under one wheel",
               0.0,
               limits::friction_coefficient},
    ModelInput{"road.friction_coefficient_front_right",
               "-",
               InputKind::number,
               {},
               &friction<wheel::front_right>,
               "peak tire-road friction under one wheel",
               0.0,
               limits::friction_coefficient},
    ModelInput{"road.friction_coefficient_rear_left",
               "-",
               InputKind::number,
               {},
               &friction<wheel::rear_left>,
               "peak tire-road friction under one wheel",
               0.0,
               limits::friction_coefficient},
    ModelInput{"road.friction_coefficient_rear_right",
               "-",
               InputKind::number,
               {},
               &friction<wheel::rear_right>,
               "peak tire-road friction under one wheel",
               0.0,
               limits::friction_coefficient},
    ModelInput{"road.grade",
               "rad",
               InputKind::number,
               {},
               [](VehicleInputs& in, double v) { in.road.grade = v; },
               "road inclination, positive nose uphill",
               -limits::road_angle,
               limits::road_angle},
    ModelInput{"road.bank",
               "rad",
               InputKind::number,
               {},
               [](VehicleInputs& in, double v) { in.road.bank = v; },
               "road cross slope, positive right side down",
               -limits::road_angle,
               limits::road_angle},
};

}  // namespace

std::span<const ModelInput> model_inputs() { return inputs; }

const ModelInput* find_model_input(std::string_view name) {
  for (const ModelInput& input : inputs) {
    if (input.name == name) return &input;
  }
  return nullptr;
}

}  // namespace hilemu::hil
