// Steering column: the torque the driver feels grows with lateral acceleration, the built-in assist
// (seed 001 eqs. 2.1-2.2) and an EPS request both lighten it, and in torque mode the driver's torque
// plus the assist turn the wheels.

#include <gtest/gtest.h>

#include <cmath>

#include "tests/emulator/test_support.hpp"

namespace hilemu::emulator {
namespace {

VehicleOutputs corner(VehicleParameters parameters, double wheel_angle, bool eps_active, double eps_torque) {
  Vehicle vehicle{parameters};
  vehicle.reset(20.0);
  VehicleInputs inputs;
  inputs.steering_wheel_angle = wheel_angle;
  inputs.eps.active = eps_active;
  inputs.eps.assist_torque = eps_torque;
  for (int i = 0; i < 5000; ++i) {
    inputs.accelerator_pedal = testing::hold_speed_pedal(vehicle.outputs(), 20.0);
    vehicle.step(inputs);
  }
  return vehicle.outputs();
}

TEST(Steering, ColumnTorqueOpposesTheTurnAndGrowsWithLateralAcceleration) {
  const VehicleParameters parameters = testing::preset("b_segment");
  const VehicleOutputs gentle = corner(parameters, 0.3, false, 0.0);
  const VehicleOutputs firm = corner(parameters, 0.9, false, 0.0);
  EXPECT_GT(gentle.column_torque, 0.0) << "holding a left turn needs a left torque";
  EXPECT_GT(gentle.self_aligning_torque, 0.0) << "the tires try to steer back to the right";
  EXPECT_GT(firm.column_torque, gentle.column_torque);
  EXPECT_GT(firm.lateral_acceleration, gentle.lateral_acceleration);
}

TEST(Steering, AssistLightensTheSteeringAndAnEpsRequestReplacesIt) {
  VehicleParameters manual = testing::preset("b_segment");
  manual.steering.assist_gain = 0.0;
  const double unassisted = corner(manual, 0.6, false, 0.0).column_torque;
  const double assisted = corner(testing::preset("b_segment"), 0.6, false, 0.0).column_torque;
  EXPECT_LT(assisted, 0.8 * unassisted);
  // An EPS ECU that provides everything the rack needs leaves the driver almost nothing to hold.
  const VehicleOutputs reference = corner(manual, 0.6, false, 0.0);
  const double full = corner(manual, 0.6, true, reference.column_torque).column_torque;
  EXPECT_LT(std::abs(full), 0.1 * unassisted);
}

TEST(Steering, DriverTorqueModeTurnsTheCarAndTheAssistAddsToIt) {
  auto yaw_after_torque = [](double gain) {
    VehicleParameters parameters = testing::preset("semar_t");
    parameters.steering.assist_gain = gain;
    Vehicle vehicle{parameters};
    vehicle.reset(15.0);
    VehicleInputs inputs;
    inputs.steering_mode = SteeringInputMode::driver_torque;
    inputs.driver_steering_torque = 1.5;
    for (int i = 0; i < 3000; ++i) vehicle.step(inputs);
    return vehicle.outputs();
  };
  const VehicleOutputs manual = yaw_after_torque(0.0);
  const VehicleOutputs assisted = yaw_after_torque(2.0);
  EXPECT_GT(manual.yaw_rate, 0.0);
  EXPECT_GT(manual.steering_wheel_angle, 0.0);
  EXPECT_GT(assisted.steering_wheel_angle, 1.5 * manual.steering_wheel_angle);
  EXPECT_NEAR(manual.column_torque, 1.5, 0.05) << "in equilibrium the torsion bar carries the driver's torque";
}

TEST(Steering, AckermannTurnsTheInnerWheelMore) {
  VehicleParameters parameters = testing::preset("semar_t");
  parameters.steering.ackermann_factor = 1.0;
  Vehicle vehicle{parameters};
  vehicle.reset(5.0);
  VehicleInputs inputs;
  inputs.steering_wheel_angle = 5.0;
  for (int i = 0; i < 2000; ++i) vehicle.step(inputs);
  const VehicleOutputs& o = vehicle.outputs();
  EXPECT_GT(o.road_wheel_angle[wheel::front_left], o.road_wheel_angle[wheel::front_right]);
  // full Ackermann: cot(outer) - cot(inner) = track / wheelbase
  EXPECT_NEAR(
      1.0 / std::tan(o.road_wheel_angle[wheel::front_right]) - 1.0 / std::tan(o.road_wheel_angle[wheel::front_left]),
      parameters.chassis.track_front / parameters.wheelbase(), 1e-3);
}

}  // namespace
}  // namespace hilemu::emulator
