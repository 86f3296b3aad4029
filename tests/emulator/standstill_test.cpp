// A car must start from standstill, stop and then stand for minutes without NaN, drift or chatter,
// whatever the stop was like: on locked wheels, with the brakes pulsing like an ABS, on a grade, on
// split mu, and with each tire model. After the stop the tire carcasses and the brakes release the
// deflection the braking force put into them (centimetres: k_carcass ~ 250-500 kN/m per tire, brake
// hold 50 kN*m/rad at the wheel), the car rocks once or twice on them and then nothing moves.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "emulator/vehicle.hpp"
#include "tests/emulator/test_support.hpp"

namespace hilemu::emulator {
namespace {

using testing::preset;

enum class Braking { locked, pulsing };

struct Stand {
  bool stopped = false;
  bool finite = true;
  double moved = 0.0;              // m, largest distance from where the car stopped, while standing
  double late_moved = 0.0;         // m, largest distance from its position 10 s after the stop
  double late_speed = 0.0;         // m/s, largest |speed| over the last 50 s
  double late_acceleration = 0.0;  // m/s^2, largest |longitudinal acceleration| over the last 50 s
  double late_yaw_rate = 0.0;      // rad/s, largest |yaw rate| over the last 50 s
  VehicleOutputs final;
};

bool all_finite(const VehicleOutputs& outputs) {
  for (const OutputSignal& signal : output_signals()) {
    if (!std::isfinite(signal.value(outputs))) return false;
  }
  return true;
}

double planar_speed(const VehicleOutputs& o) { return std::hypot(o.vehicle_speed, o.lateral_velocity); }

double distance(double x0, double y0, const VehicleOutputs& o) {
  return std::hypot(o.position_x - x0, o.position_y - y0);
}

// Brakes from `speed` with the preset's full master pressure (constant, or switched on and off every
// 50 ms as an ABS pump does) until the car stops (below 1 cm/s: a car spinning on split mu has
// vx = 0 while it still slides sideways), then holds the full pressure for 60 s.
Stand stop_and_stand(const VehicleParameters& parameters, Braking braking, double speed, double grade = 0.0,
                     PerWheel<double> friction = {1.0, 1.0, 1.0, 1.0}) {
  Vehicle vehicle{parameters};
  vehicle.reset(speed);
  VehicleInputs inputs;
  inputs.road.grade = grade;
  inputs.road.friction_coefficient = friction;
  Stand stand;
  const double full = parameters.brakes.max_pressure;
  for (int i = 0; i < 30000; ++i) {
    const bool pressure_on = braking == Braking::locked || (i / 50) % 2 == 0;
    inputs.master_cylinder_pressure = pressure_on ? full : 0.0;
    vehicle.step(inputs);
    stand.finite = stand.finite && all_finite(vehicle.outputs());
    if (planar_speed(vehicle.outputs()) < 0.01) {
      stand.stopped = true;
      break;
    }
  }
  const double stop_x = vehicle.outputs().position_x, stop_y = vehicle.outputs().position_y;
  inputs.master_cylinder_pressure = full;
  double late_x = 0.0, late_y = 0.0;
  for (int i = 0; i < 60000; ++i) {
    vehicle.step(inputs);
    const VehicleOutputs& o = vehicle.outputs();
    stand.finite = stand.finite && all_finite(o);
    stand.moved = std::max(stand.moved, distance(stop_x, stop_y, o));
    if (i == 10000) {
      late_x = o.position_x;
      late_y = o.position_y;
    }
    if (i >= 10000) {
      stand.late_moved = std::max(stand.late_moved, distance(late_x, late_y, o));
      stand.late_speed = std::max(stand.late_speed, planar_speed(o));
      stand.late_acceleration = std::max(stand.late_acceleration, std::abs(o.longitudinal_acceleration));
      stand.late_yaw_rate = std::max(stand.late_yaw_rate, std::abs(o.yaw_rate));
    }
  }
  stand.final = vehicle.outputs();
  return stand;
}

// What "standing" means: the release of the tire and brake compliance moves the car by centimetres
// (before the carcass model bounded the deflection by friction it rolled back 12 cm at -0.9 m/s),
// and 10 s after the stop nothing moves any more: no creep, no residual oscillation.
void expect_stands(const Stand& stand, const std::string& what) {
  ASSERT_TRUE(stand.stopped) << what << ": never stopped";
  EXPECT_TRUE(stand.finite) << what;
  EXPECT_LT(stand.moved, 0.05) << what << ": moved after the stop";
  EXPECT_LT(stand.late_moved, 1e-5) << what << ": drifts while standing";
  EXPECT_LT(stand.late_speed, 1e-4) << what << ": still moving 10 s after the stop";
  EXPECT_LT(stand.late_acceleration, 1e-3) << what << ": chatter while standing";
  EXPECT_LT(std::abs(stand.final.vehicle_speed), 1e-6) << what;
  for (std::size_t w = 0; w < wheel::count; ++w) {
    EXPECT_LT(std::abs(stand.final.wheel_angular_speed[w]), 1e-5) << what << " wheel " << w;
  }
}

VehicleParameters with_tire(const std::string& name, TireModelKind tire) {
  VehicleParameters parameters = preset(name);
  parameters.tires.model = tire;
  return parameters;
}

struct TireCase {
  std::string label;
  VehicleParameters parameters;
};

// Each tire model on a preset made for it, and Dugoff/saturating/Magic Formula on the same car.
std::vector<TireCase> tire_cases() {
  return {{"semar_t dugoff", preset("semar_t")},
          {"semar_t saturating", with_tire("semar_t", TireModelKind::saturating)},
          {"semar_t magic_formula", with_tire("semar_t", TireModelKind::magic_formula)},
          {"b_segment saturating", preset("b_segment")},
          {"b_segment dugoff", with_tire("b_segment", TireModelKind::dugoff)},
          {"volvo_s90 magic_formula", preset("volvo_s90")}};
}

TEST(Standstill, ACarStoppedOnLockedWheelsStandsWithEachTireModel) {
  for (const TireCase& c : tire_cases()) {
    const Stand stand = stop_and_stand(c.parameters, Braking::locked, 60.0 / 3.6);
    expect_stands(stand, c.label + ", locked");
  }
}

// A pulsing pressure (locking and releasing the wheels ten times a second) leaves whatever deflection
// the last pulse put in: the stop must still end at rest.
TEST(Standstill, ACarStoppedWithPulsingBrakesStandsWithEachTireModel) {
  for (const TireCase& c : tire_cases()) {
    const Stand stand = stop_and_stand(c.parameters, Braking::pulsing, 60.0 / 3.6);
    expect_stands(stand, c.label + ", pulsing");
  }
}

// On a 15 % grade the locked wheels hold the car (mu = 1 > 0.15) whether it stopped going up or down;
// the tires then carry the grade force m g sin(grade) for ever, and must not creep under it.
TEST(Standstill, ACarStoppedOnAGradeStandsUphillAndDownhill) {
  for (const TireCase& c : tire_cases()) {
    for (double grade : {std::atan(0.15), -std::atan(0.15)}) {
      const Stand stand = stop_and_stand(c.parameters, Braking::locked, 40.0 / 3.6, grade);
      expect_stands(stand, c.label + (grade > 0.0 ? ", uphill" : ", downhill"));
    }
  }
}

// Split mu: the left wheels brake on 0.9, the right on 0.2; the car yaws while sliding and must come
// to rest with its heading frozen, not keep turning on the unequal deflections.
TEST(Standstill, ACarStoppedOnSplitMuStandsWithoutTurning) {
  for (const TireCase& c : tire_cases()) {
    const Stand stand = stop_and_stand(c.parameters, Braking::locked, 60.0 / 3.6, 0.0, {0.9, 0.2, 0.9, 0.2});
    expect_stands(stand, c.label + ", split mu");
    EXPECT_LT(stand.late_yaw_rate, 1e-6) << c.label << ": still turning while standing";
  }
}

// From rest, with nothing applied the car stays exactly at rest; with the pedal it pulls away
// smoothly (the speed rises monotonically, no chatter of the slip at 0 km/h), then it brakes to a
// stop and stands again.
TEST(Standstill, StartsFromRestWithEachTireModelWithoutChatter) {
  for (const TireCase& c : tire_cases()) {
    Vehicle vehicle{c.parameters};
    vehicle.reset(0.0);
    VehicleInputs inputs;
    for (int i = 0; i < 5000; ++i) vehicle.step(inputs);
    EXPECT_EQ(vehicle.outputs().vehicle_speed, 0.0) << c.label;
    EXPECT_EQ(vehicle.outputs().position_x, 0.0) << c.label;
    inputs.accelerator_pedal = 0.5;
    double previous = 0.0;
    int decreases = 0;
    for (int i = 0; i < 4000; ++i) {
      vehicle.step(inputs);
      const double speed = vehicle.outputs().vehicle_speed;
      ASSERT_TRUE(all_finite(vehicle.outputs())) << c.label;
      if (speed < previous - 1e-6) ++decreases;
      previous = speed;
    }
    EXPECT_GT(previous, 3.0) << c.label;
    EXPECT_LT(decreases, 20) << c.label << ": the speed should rise monotonically from rest";
    inputs.accelerator_pedal = 0.0;
    inputs.master_cylinder_pressure = 40e5;
    for (int i = 0; i < 30000; ++i) vehicle.step(inputs);
    EXPECT_LT(std::abs(vehicle.outputs().vehicle_speed), 1e-6) << c.label << ": did not come to rest";
  }
}

}  // namespace
}  // namespace hilemu::emulator
