// Powertrain: the engine map honours the seed 002 figures it was built from, the EV motor its
// limits, and the gearbox/launch logic drives a car away from standstill in the requested direction.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "emulator/powertrain.hpp"
#include "tests/emulator/test_support.hpp"

namespace hilemu::emulator {
namespace {

constexpr double rpm = 2.0 * std::numbers::pi / 60.0;

TEST(Powertrain, VolvoEngineMapPassesThroughTheSeed002Figures) {
  const Powertrain powertrain{testing::preset("volvo_s90").powertrain};
  // seed 002 section 5.7.1: 480 N*m between 1750 and 2500 rpm, 173 kW at 4000 rpm
  EXPECT_DOUBLE_EQ(powertrain.engine_torque(1750.0 * rpm, 1.0), 480.0);
  EXPECT_DOUBLE_EQ(powertrain.engine_torque(2100.0 * rpm, 1.0), 480.0);
  EXPECT_NEAR(powertrain.engine_torque(4000.0 * rpm, 1.0) * 4000.0 * rpm, 173e3, 0.5e3);
  for (double speed = 1000.0; speed <= 4900.0; speed += 100.0) {
    EXPECT_LE(powertrain.engine_torque(speed * rpm, 1.0) * speed * rpm, 173.5e3) << speed << " rpm";
  }
  EXPECT_LT(powertrain.engine_torque(5000.0 * rpm, 1.0), 0.0) << "fuel cut at the maximum speed";
  EXPECT_LT(powertrain.engine_torque(2000.0 * rpm, 0.0), 0.0) << "engine braking at zero pedal";
}

TEST(Powertrain, FirstGearIsLimitedTo75PercentOfPeakTorque) {
  Powertrain powertrain{testing::preset("volvo_s90").powertrain};
  powertrain.reset(0.0);
  const DriveCommand command = powertrain.update({10.0, 10.0, 10.0, 10.0}, 1.0, DirectionRequest::drive, 0.001);
  ASSERT_EQ(command.gear, 1);
  const CombustionDriveParameters& engine = testing::preset("volvo_s90").powertrain.combustion;
  const double ratio = engine.gear_ratios[0] * engine.final_drive_ratio;
  EXPECT_NEAR(command.wheel_torque, 0.75 * 480.0 * ratio * 0.9, 1e-9);  // seed 002 section 6.2, eq. (2.10)
  EXPECT_DOUBLE_EQ(command.share[wheel::front_left], 0.25);             // AWD 50/50, open differentials
}

TEST(Powertrain, ElectricMotorIsTorqueThenPowerLimited) {
  const PowertrainParameters parameters = testing::preset("semar_t").powertrain;
  const Powertrain powertrain{parameters};
  EXPECT_DOUBLE_EQ(powertrain.motor_torque_limit(10.0), parameters.electric.max_torque);
  EXPECT_NEAR(powertrain.motor_torque_limit(700.0) * 700.0, parameters.electric.max_power, 1e-6);
  EXPECT_DOUBLE_EQ(powertrain.motor_torque_limit(parameters.electric.max_speed + 1.0), 0.0);
}

TEST(Powertrain, FullThrottleUpshiftsThroughTheGearsWithoutHunting) {
  const VehicleParameters parameters = testing::preset("volvo_s90");
  Vehicle vehicle{parameters};
  vehicle.reset(0.0);
  VehicleInputs inputs;
  inputs.accelerator_pedal = 1.0;
  int gear = 1, shifts = 0;
  double time_to_100 = -1.0;
  for (int i = 0; i < 20000; ++i) {
    vehicle.step(inputs);
    const VehicleOutputs& o = vehicle.outputs();
    EXPECT_GE(o.gear, gear) << "no downshift at full throttle";
    if (o.gear != gear) ++shifts;
    gear = o.gear;
    EXPECT_LE(o.engine_speed, parameters.powertrain.combustion.max_speed * 1.01);
    if (time_to_100 < 0.0 && o.vehicle_speed >= 100.0 / 3.6) time_to_100 = vehicle.time();
  }
  EXPECT_GE(shifts, 4);
  // Plausibility only (the engine map is an assumption): a 2 t, 173 kW car does 0-100 in 6-12 s.
  EXPECT_GT(time_to_100, 6.0);
  EXPECT_LT(time_to_100, 12.0);
}

TEST(Powertrain, ReverseDrivesBackwardsAndNeutralCoasts) {
  for (const char* name : {"semar_t", "b_segment"}) {
    Vehicle vehicle{testing::preset(name)};
    vehicle.reset(0.0);
    VehicleInputs inputs;
    inputs.direction = DirectionRequest::reverse;
    inputs.accelerator_pedal = 0.3;
    for (int i = 0; i < 3000; ++i) vehicle.step(inputs);
    EXPECT_LT(vehicle.outputs().vehicle_speed, -1.0) << name;
    EXPECT_EQ(vehicle.outputs().gear, -1) << name;
    inputs.direction = DirectionRequest::neutral;
    const double speed = vehicle.outputs().vehicle_speed;
    for (int i = 0; i < 1000; ++i) vehicle.step(inputs);
    EXPECT_EQ(vehicle.outputs().gear, 0);
    EXPECT_GT(vehicle.outputs().vehicle_speed, speed) << "coasting: resistances slow the reversing car";
    // Only the gearbox output inertia is still coupled: the shaft torque is what decelerates it.
    for (const double torque : vehicle.outputs().drive_torque) EXPECT_LT(std::abs(torque), 2.0);
  }
}

}  // namespace
}  // namespace hilemu::emulator
