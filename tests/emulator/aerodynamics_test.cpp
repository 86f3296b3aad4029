// Aerodynamic forces from the air-relative velocity: drag from the relative longitudinal speed (a
// headwind adds to it), a side force and yaw moment from the crosswind, and a car that stands in a
// gale without being blown away or creeping.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "emulator/aerodynamics.hpp"
#include "emulator/vehicle.hpp"
#include "tests/emulator/test_support.hpp"

namespace hilemu::emulator {
namespace {

using testing::preset;

AeroParameters aero() {
  AeroParameters p;
  p.drag_coefficient = 0.3;
  p.frontal_area = 2.0;
  p.air_density = 1.2;
  p.side_force_coefficient = 1.2;
  p.side_area = 4.0;
  p.centre_of_pressure_ahead_of_cg = 0.4;
  return p;
}

TEST(Aerodynamics, DragComesFromTheAirRelativeLongitudinalSpeed) {
  const Aerodynamics air{aero()};
  // 25 m/s into a 10 m/s headwind is 35 m/s of air: 1/2 rho C_D A 35^2.
  EXPECT_DOUBLE_EQ(air.forces(25.0, 0.0, -10.0, 0.0).longitudinal, -0.5 * 1.2 * 0.3 * 2.0 * 35.0 * 35.0);
  // A tailwind as fast as the car: no drag; faster than the car: it pushes.
  EXPECT_DOUBLE_EQ(air.forces(25.0, 0.0, 25.0, 0.0).longitudinal, 0.0);
  EXPECT_GT(air.forces(25.0, 0.0, 30.0, 0.0).longitudinal, 0.0);
  EXPECT_EQ(air.forces(25.0, 0.0, 0.0, 0.0).lateral, 0.0) << "no sideslip, no wind: no side force";
}

TEST(Aerodynamics, ACrosswindPushesDownwindAndYawsThroughTheCentreOfPressure) {
  const Aerodynamics air{aero()};
  // Standing in a 20 m/s wind from the right (air moving to +y): the cross-flow drag of the side.
  const AeroForces standing = air.forces(0.0, 0.0, 0.0, 20.0);
  EXPECT_DOUBLE_EQ(standing.lateral, 0.5 * 1.2 * 1.2 * 4.0 * 20.0 * 20.0);
  EXPECT_DOUBLE_EQ(standing.yaw_moment, 0.4 * standing.lateral) << "ahead of the CG: the nose turns downwind";
  // Driving at 30 m/s through it: C_Y = C_s sin(beta_air), F = 1/2 rho C_s A_s |V_air| v_air.
  const AeroForces driving = air.forces(30.0, 0.0, 0.0, 20.0);
  EXPECT_DOUBLE_EQ(driving.lateral, 0.5 * 1.2 * 1.2 * 4.0 * std::hypot(30.0, 20.0) * 20.0);
  // Mirror: a wind from the left gives exactly the negative side force and yaw moment.
  EXPECT_EQ(air.forces(30.0, 0.0, 0.0, -20.0).lateral, -driving.lateral);
  EXPECT_EQ(air.forces(30.0, 0.0, 0.0, -20.0).yaw_moment, -driving.yaw_moment);
}

TEST(Aerodynamics, EarthFrameWindTurnsIntoTheVehicleFrame) {
  double along = 0.0, across = 0.0;
  // Heading 90 deg (driving along +Y): a wind blowing along +Y is a tailwind.
  wind_in_vehicle_frame(0.0, 10.0, 1.0, 0.0, along, across);
  EXPECT_DOUBLE_EQ(along, 10.0);
  EXPECT_DOUBLE_EQ(across, 0.0);
  // Heading 0: the same wind comes from the right.
  wind_in_vehicle_frame(0.0, 10.0, 0.0, 1.0, along, across);
  EXPECT_DOUBLE_EQ(along, 0.0);
  EXPECT_DOUBLE_EQ(across, 10.0);
}

// Both models apply the wind: the outputs carry the aerodynamic forces, a headwind slows a coasting
// car faster, and a gust from the right pushes it left and yaws it left.
TEST(Aerodynamics, BothModelsFeelTheWind) {
  for (ModelKind kind : {ModelKind::two_track, ModelKind::bicycle}) {
    const VehicleParameters parameters = preset("b_segment");
    Vehicle calm{parameters, 0.001, kind}, headwind{parameters, 0.001, kind}, gust{parameters, 0.001, kind};
    calm.reset(25.0);
    headwind.reset(25.0);
    gust.reset(25.0);
    VehicleInputs inputs;
    inputs.direction = DirectionRequest::neutral;
    VehicleInputs against = inputs, across = inputs;
    against.wind.velocity_x = -10.0;
    across.wind.velocity_y = 15.0;
    for (int i = 0; i < 3000; ++i) {
      calm.step(inputs);
      headwind.step(against);
      gust.step(across);
    }
    const char* name = kind == ModelKind::bicycle ? "bicycle" : "two_track";
    EXPECT_LT(headwind.outputs().vehicle_speed, calm.outputs().vehicle_speed - 0.2) << name;
    EXPECT_LT(headwind.outputs().aerodynamic_force_longitudinal, calm.outputs().aerodynamic_force_longitudinal) << name;
    EXPECT_GT(gust.outputs().position_y, 0.2) << name;
    EXPECT_GT(gust.outputs().heading, 0.0) << name << ": the nose turns downwind";
    EXPECT_GT(gust.outputs().aerodynamic_force_lateral, 0.0) << name;
    EXPECT_EQ(calm.outputs().position_y, 0.0) << name;
  }
}

// A braked car in a 25 m/s side wind (a storm: ~1.5 kN on a small car's side) is held by the lateral
// deflection of its tires: it moves by millimetres once, then not at all. (Unbraked, the aligning
// torque steers the wheels a little through the column compliance, the side force then has a
// longitudinal component of ~1 N and the car rolls at ~1 mm/s: rolling resistance is regularised
// below 1 rad/s, docs/model.md section 8, so it holds no static force.)
TEST(Aerodynamics, ABrakedCarStandsInAStormWithoutCreeping) {
  for (double pressure : {10e5, 30e5}) {
    const VehicleParameters parameters = preset("semar_t");
    Vehicle vehicle{parameters};
    vehicle.reset(0.0);
    VehicleInputs inputs;
    inputs.master_cylinder_pressure = pressure;
    inputs.wind.velocity_y = 25.0;
    double y10 = 0.0;
    for (int i = 0; i < 60000; ++i) {
      vehicle.step(inputs);
      if (i == 10000) y10 = vehicle.outputs().position_y;
    }
    const VehicleOutputs& o = vehicle.outputs();
    EXPECT_GT(o.aerodynamic_force_lateral, 1000.0);
    EXPECT_GT(o.position_y, 0.0) << "the tires deflect downwind";
    EXPECT_LT(o.position_y, 0.02) << "by millimetres";
    EXPECT_LT(std::abs(o.position_y - y10), 1e-6) << "and then the car stays: no lateral creep";
    EXPECT_LT(std::abs(o.lateral_velocity), 1e-9);
    EXPECT_LT(std::abs(o.vehicle_speed), 1e-6);
  }
}

}  // namespace
}  // namespace hilemu::emulator
