// Roads (docs/road.md): the piecewise road and its lookup under each wheel, the road-file reader and
// its located errors, and grade and bank in both models against the gravity they must exert.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "emulator/road.hpp"
#include "emulator/road_loader.hpp"
#include "emulator/vehicle.hpp"
#include "tests/emulator/test_support.hpp"

namespace hilemu::emulator {
namespace {

using testing::preset;

// --- the piecewise road ------------------------------------------------------------------------------

TEST(StepFunction, HoldsEachValueFromItsStartAndTheFirstOneBehindTheStart) {
  const StepFunction f{{0.0, 10.0, 20.0}, {1.0, 2.0, 3.0}};
  EXPECT_EQ(f(-5.0), 1.0);  // behind the start: where the rear wheels begin
  EXPECT_EQ(f(0.0), 1.0);
  EXPECT_EQ(f(9.999), 1.0);
  EXPECT_EQ(f(10.0), 2.0);  // a breakpoint belongs to the piece it starts
  EXPECT_EQ(f(25.0), 3.0);
  EXPECT_THROW((StepFunction{{0.0, 0.0}, {1.0, 2.0}}), std::invalid_argument);
  EXPECT_THROW((StepFunction{{0.0, 5.0}, {1.0}}), std::invalid_argument);
}

TEST(StepFunction, APatchChangesOnlyItsOwnStretch) {
  StepFunction f{{0.0, 10.0, 20.0}, {1.0, 2.0, 3.0}};
  f.paint(5.0, 15.0, 9.0);  // across a breakpoint: what was at 15 (2.0) resumes there
  EXPECT_EQ(f(4.9), 1.0);
  EXPECT_EQ(f(5.0), 9.0);
  EXPECT_EQ(f(12.0), 9.0);
  EXPECT_EQ(f(15.0), 2.0);
  EXPECT_EQ(f(20.0), 3.0);
  f.paint(30.0, 31.0, 0.5);  // beyond the last breakpoint
  EXPECT_EQ(f(29.0), 3.0);
  EXPECT_EQ(f(30.5), 0.5);
  EXPECT_EQ(f(31.0), 3.0);
  f.paint(0.0, 40.0, 7.0);  // covers everything it ever held
  EXPECT_EQ(f(0.0), 7.0);
  EXPECT_EQ(f(39.0), 7.0);
  EXPECT_EQ(f(40.0), 3.0);
}

// Each wheel is looked up at the CG's travelled distance plus its own offset: on a mu jump the front
// wheels meet the new friction l_f before the CG gets there, the rear wheels l_r after.
TEST(RoadTracker, EachWheelMeetsAFrictionChangeAtItsOwnPosition) {
  const VehicleParameters parameters = preset("volvo_s90");
  const double front = parameters.chassis.cg_to_front_axle, rear = parameters.chassis.cg_to_rear_axle;
  auto road = std::make_shared<const PiecewiseRoad>(StepFunction{{0.0, 50.0}, {0.9, 0.2}},
                                                    StepFunction{{0.0, 50.0}, {0.9, 0.2}}, StepFunction{0.0},
                                                    StepFunction{0.0});
  RoadTracker tracker{road, parameters};
  VehicleOutputs outputs;
  outputs.vehicle_speed = 10.0;
  tracker.reset(outputs, 50.0 - front - 0.01);
  RoadConditions c = tracker.conditions();
  EXPECT_EQ(c.friction_coefficient[wheel::front_left], 0.9);
  tracker.advance(outputs, 0.002);  // 2 cm further: the front axle is past the jump
  c = tracker.conditions();
  EXPECT_EQ(c.friction_coefficient[wheel::front_left], 0.2);
  EXPECT_EQ(c.friction_coefficient[wheel::front_right], 0.2);
  EXPECT_EQ(c.friction_coefficient[wheel::rear_left], 0.9);
  tracker.reset(outputs, 50.0 + rear + 0.01);
  EXPECT_EQ(tracker.conditions().friction_coefficient[wheel::rear_right], 0.2);
}

// The distance is the path length, trapezoidal: sideways sliding counts, reversing goes back.
TEST(RoadTracker, DistanceIsThePathLengthAndReversingGoesBack) {
  auto road = std::make_shared<const PiecewiseRoad>(PiecewiseRoad::uniform(1.0));
  RoadTracker tracker{road, preset("b_segment")};
  VehicleOutputs outputs;
  outputs.vehicle_speed = 3.0;
  outputs.lateral_velocity = 4.0;
  tracker.reset(outputs);
  tracker.advance(outputs, 1.0);
  EXPECT_DOUBLE_EQ(tracker.distance(), 5.0);
  outputs.vehicle_speed = -2.0;
  outputs.lateral_velocity = 0.0;
  tracker.reset(outputs, 10.0);
  tracker.advance(outputs, 1.0);
  EXPECT_DOUBLE_EQ(tracker.distance(), 8.0);
}

TEST(RoadTracker, LeftWheelsReadTheLeftPathAndRightWheelsTheRight) {
  auto road = std::make_shared<const PiecewiseRoad>(PiecewiseRoad::split(0.2, 0.9));
  const RoadTracker tracker{road, preset("semar_t")};
  const RoadConditions c = tracker.conditions();
  EXPECT_EQ(c.friction_coefficient[wheel::front_left], 0.2);
  EXPECT_EQ(c.friction_coefficient[wheel::rear_left], 0.2);
  EXPECT_EQ(c.friction_coefficient[wheel::front_right], 0.9);
  EXPECT_EQ(c.friction_coefficient[wheel::rear_right], 0.9);
}

// --- the road file -----------------------------------------------------------------------------------

std::string error_of(const std::string& text) {
  try {
    parse_road(text, "road.toml");
  } catch (const RoadError& error) {
    EXPECT_EQ(error.exit_status(), 2);
    return error.what();
  }
  return "no error";
}

// A 40 000-deep dotted key (a 100 KB line) overflowed the stack inside the TOML parser; every
// loader (roads, presets, mappings, faults, sweeps, a recording's config.toml) checks the depth first.
TEST(RoadFile, KeysNestedDeeperThanTheParserCanRecurseAreALocatedErrorNotACrash) {
  std::string key = "a";
  for (int index = 0; index < 40000; ++index) key += ".a";
  EXPECT_EQ(error_of("[road]\n" + key + " = 1\n"),
            "road.toml:2:1: error: keys or table headers nested more than 64 deep (the most a file may nest: the "
            "TOML parser recurses once per level)");
}

TEST(RoadFile, ReadsSegmentsCarriesUnsetValuesForwardAndPaintsPatches) {
  const RoadFile file = parse_road(R"(description = "test road"
[[segment]]
from_m = 0
friction = 0.9
grade_percent = 10

[[segment]]
from_m = 100
left_friction = 0.2
bank_percent = -5

[[patch]]
from_m = 20
to_m = 30
side = "right"
friction = 0.1
)",
                                   "road.toml");
  EXPECT_EQ(file.description, "test road");
  EXPECT_EQ(file.segments, 2u);
  EXPECT_EQ(file.patches, 1u);
  const Road& road = *file.road;
  EXPECT_EQ(road.friction(RoadSide::left, 50.0), 0.9);
  EXPECT_EQ(road.friction(RoadSide::right, 25.0), 0.1);
  EXPECT_EQ(road.friction(RoadSide::right, 30.0), 0.9);
  EXPECT_EQ(road.friction(RoadSide::left, 25.0), 0.9);
  EXPECT_EQ(road.friction(RoadSide::left, 150.0), 0.2);
  EXPECT_EQ(road.friction(RoadSide::right, 150.0), 0.9);  // not given in segment 2: carried forward
  EXPECT_DOUBLE_EQ(road.grade(50.0), std::atan(0.1));
  EXPECT_DOUBLE_EQ(road.grade(150.0), std::atan(0.1));  // carried forward too
  EXPECT_EQ(road.bank(50.0), 0.0);
  EXPECT_DOUBLE_EQ(road.bank(150.0), std::atan(-0.05));
}

TEST(RoadFile, NonIncreasingDistancesAreRefusedAtTheirLineAndColumn) {
  EXPECT_EQ(error_of("[[segment]]\nfrom_m = 0\nfriction = 1\n[[segment]]\nfrom_m = 50\n[[segment]]\nfrom_m = 50\n"),
            "road.toml:7:10: error: segment[3].from_m: 50 m is not greater than the previous segment's 50 m (line "
            "5): distances must be strictly increasing");
  EXPECT_NE(error_of("[[segment]]\nfrom_m = 0\nfriction = 1\n[[segment]]\nfrom_m = -3\n")
                .find("road.toml:5:10: error: "
                      "segment[2].from_m: -3 is "
                      "outside [0, 1e+06] m"),
            std::string::npos);
  EXPECT_NE(error_of("[[segment]]\nfrom_m = 5\nfriction = 1\n")
                .find("road.toml:2:10: error: segment[1].from_m: the "
                      "first segment must start at 0"),
            std::string::npos);
  EXPECT_NE(error_of("[[segment]]\nfrom_m = 0\nfriction = 1\n[[patch]]\nfrom_m = 9\nto_m = 9\nfriction = 0.1\n")
                .find("road.toml:6:8: error: patch[1].to_m: 9 m must be greater than from_m (9 m)"),
            std::string::npos);
}

TEST(RoadFile, FrictionOutsideZeroToTwoIsRefused) {
  EXPECT_EQ(error_of("[[segment]]\nfrom_m = 0\nfriction = 2.5\n"),
            "road.toml:3:12: error: segment[1].friction: 2.5 is outside [0, 2]");
  EXPECT_EQ(error_of("[[segment]]\nfrom_m = 0\nleft_friction = -0.1\nright_friction = 1\n"),
            "road.toml:3:17: error: segment[1].left_friction: -0.1 is outside [0, 2]");
  EXPECT_EQ(error_of("[[segment]]\nfrom_m = 0\nfriction = 1\n[[patch]]\nfrom_m = 1\nto_m = 2\nfriction = 3\n"),
            "road.toml:7:12: error: patch[1].friction: 3 is outside [0, 2]");
  EXPECT_NE(error_of("[[segment]]\nfrom_m = 0\nfriction = 1\ngrade_percent = 80\n")
                .find("road.toml:4:17: error: "
                      "segment[1].grade_percent: 80 is "
                      "outside [-60, 60] %"),
            std::string::npos);
}

TEST(RoadFile, UnknownKeysAndWrongTypesAreRefusedWithASuggestion) {
  EXPECT_EQ(error_of("[[segment]]\nfrom_m = 0\nfrition = 1\n"),
            "road.toml:3:1: error: unknown key 'segment[1].frition'; did you mean 'segment[1].friction'? (allowed "
            "here: from_m friction left_friction right_friction grade_percent bank_percent)");
  EXPECT_NE(error_of("segments = 1\n").find("road.toml:1:1: error: unknown key 'segments'; did you mean 'segment'?"),
            std::string::npos);
  EXPECT_EQ(error_of("[[segment]]\nfrom_m = \"zero\"\nfriction = 1\n"),
            "road.toml:2:10: error: segment[1].from_m: expected a number, not a string");
  EXPECT_NE(error_of("[segment]\nfrom_m = 0\n").find("road.toml:1:1: error: segment: expected an array of tables"),
            std::string::npos);
  EXPECT_NE(error_of("[[segment]]\nfrom_m = 0\nfriction = 1\n[[patch]]\nfrom_m = 1\nto_m = 2\nfriction = 0.1\n"
                     "side = \"rigth\"\n")
                .find("road.toml:8:8: error: patch[1].side: 'rigth' is not one of left, right, both; did you mean "
                      "'right'?"),
            std::string::npos);
  EXPECT_NE(error_of("[[segment]]\nfrom_m = 0\nleft_friction = 1\n").find("the first segment must give friction"),
            std::string::npos);
  EXPECT_NE(error_of("[[segment]]\nfrom_m = 0\nfriction = 1\nleft_friction = 1\n").find("exclude each other"),
            std::string::npos);
  EXPECT_NE(error_of("[[segment]]\nfrom_m = 0\nfriction = 1\nx = [\n").find("road.toml:4:"), std::string::npos);
  EXPECT_NE(error_of("").find("no [[segment]]"), std::string::npos);
}

// Memory is bounded: a file may hold max_road_segments segments, not one more.
TEST(RoadFile, TooManySegmentsAreRefused) {
  std::string text;
  for (std::size_t i = 0; i <= max_road_segments; ++i) {
    text += "[[segment]]\nfrom_m = " + std::to_string(i) + "\nfriction = 1\n";
  }
  const std::string error = error_of(text);
  EXPECT_NE(error.find("error: segment: more than 10000 entries (the limit"), std::string::npos) << error;
  EXPECT_NE(error.find("road.toml:30001:"), std::string::npos) << error;
  EXPECT_NE(error_of(std::string(max_road_file_bytes + 1, '#')).find("a road file may have"), std::string::npos);
}

TEST(RoadFile, EveryShippedRoadLoads) {
  const std::vector<std::string> names = available_roads();
  ASSERT_GE(names.size(), 6u);
  for (const std::string& name : names) {
    const RoadFile file = load_road(find_road(name));
    EXPECT_FALSE(file.description.empty()) << name;
  }
  const RoadFile split = load_road(find_road("split_mu"));
  EXPECT_EQ(split.road->friction(RoadSide::left, 10.0), 0.2);
  EXPECT_EQ(split.road->friction(RoadSide::right, 10.0), 0.9);
  const RoadFile checkerboard = load_road(find_road("checkerboard"));
  EXPECT_EQ(checkerboard.road->friction(RoadSide::left, 5.0), 0.9);
  EXPECT_EQ(checkerboard.road->friction(RoadSide::right, 5.0), 0.2);
  EXPECT_EQ(checkerboard.road->friction(RoadSide::left, 15.0), 0.2);
  EXPECT_EQ(checkerboard.road->friction(RoadSide::right, 215.0), 0.9);
  EXPECT_THROW(find_road("split_my"), RoadError);
  try {
    find_road("split_my");
  } catch (const RoadError& error) {
    EXPECT_NE(std::string{error.what()}.find("did you mean 'split_mu'?"), std::string::npos) << error.what();
  }
}

// --- grade and bank in the models ----------------------------------------------------------------

// Longitudinal acceleration after `seconds` of coasting in neutral from 20 m/s on `grade`.
double coasting_acceleration(const VehicleParameters& parameters, ModelKind kind, double grade, double seconds) {
  Vehicle vehicle{parameters, 0.001, kind};
  vehicle.reset(20.0);
  VehicleInputs inputs;
  inputs.direction = DirectionRequest::neutral;
  inputs.road.grade = grade;
  const int steps = static_cast<int>(std::lround(seconds / 0.001));
  for (int i = 0; i < steps; ++i) vehicle.step(inputs);
  return vehicle.outputs().longitudinal_acceleration;
}

// On a 10 % grade (atan 0.1 = 5.71 deg) gravity pulls m g sin(atan 0.1) = 0.976 m/s^2 x m back. The
// flat run at the same time cancels what does not change with the grade; the air is switched off so
// that the lower speed uphill does not change the drag. What is left, exactly:
//   flat - uphill = (m g sin(grade) - C_rr m g (1 - cos(grade))) / m_eff
// where the rolling resistance falls with the normal load m g cos(grade), and m_eff is the mass plus
// the rotating inertias referred to the wheel radius (two-track: four wheels and, in neutral, the
// gearbox output or the motor rotor, (sum J_wheel + J_driveline)/R^2; the bicycle has none).
TEST(RoadGrade, A10PercentGradeDeceleratesACoastingCarByGSinGradeInBothModels) {
  const double grade = std::atan(0.1);
  for (const char* name : testing::all_presets) {
    for (ModelKind kind : {ModelKind::two_track, ModelKind::bicycle}) {
      VehicleParameters parameters = preset(name);
      parameters.aero.air_density = 0.0;
      const double mass = parameters.total_mass();
      const double radius = parameters.wheels.radius;
      const PowertrainParameters& drive = parameters.powertrain;
      const double driveline =
          drive.kind == PowertrainKind::electric
              ? drive.electric.rotor_inertia * drive.electric.reduction_ratio * drive.electric.reduction_ratio
              : drive.combustion.transmission_inertia * drive.combustion.final_drive_ratio *
                    drive.combustion.final_drive_ratio;
      const double rotating =
          kind == ModelKind::bicycle
              ? 0.0
              : (2.0 * parameters.wheels.inertia_front + 2.0 * parameters.wheels.inertia_rear + driveline) /
                    (radius * radius);
      const double weight = mass * standard_gravity;
      const double rolling = parameters.wheels.rolling_resistance_coefficient * weight * (1.0 - std::cos(grade));
      const double expected = (weight * std::sin(grade) - rolling) / (mass + rotating);
      const double flat = coasting_acceleration(parameters, kind, 0.0, 1.0);
      const double uphill = coasting_acceleration(parameters, kind, grade, 1.0);
      const double downhill = coasting_acceleration(parameters, kind, -grade, 1.0);
      const char* model = kind == ModelKind::bicycle ? "bicycle" : "two_track";
      EXPECT_NEAR(flat - uphill, expected, 0.002 * expected) << name << " " << model;
      EXPECT_NEAR(downhill - flat, (weight * std::sin(grade) + rolling) / (mass + rotating), 0.002 * expected)
          << name << " " << model;
      EXPECT_GT(flat - uphill, standard_gravity * std::sin(grade) * 0.94) << name << " " << model;
    }
  }
}

// A car parked (brakes on) on a bank of angle b holds still, and its tires carry exactly the
// downhill pull m g sin(b) (towards +y, against gravity's -y pull on a right-down bank); its load on
// the road normal is m g cos(b).
TEST(RoadBank, AParkedCarOnABankNeedsLateralTireForceMgSinB) {
  const double bank = std::atan(0.10);
  for (const char* name : {"semar_t", "b_segment", "volvo_s90"}) {
    const VehicleParameters parameters = preset(name);
    Vehicle vehicle{parameters};
    vehicle.reset(0.0);
    VehicleInputs inputs;
    inputs.master_cylinder_pressure = 30e5;
    inputs.road.bank = bank;
    for (int i = 0; i < 5000; ++i) vehicle.step(inputs);
    const VehicleOutputs& o = vehicle.outputs();
    double lateral = 0.0, vertical = 0.0;
    for (std::size_t w = 0; w < wheel::count; ++w) {
      lateral += o.tire_lateral_force[w];
      vertical += o.tire_vertical_force[w];
    }
    const double weight = parameters.total_mass() * standard_gravity;
    EXPECT_NEAR(lateral, weight * std::sin(bank), 0.005 * weight * std::sin(bank)) << name;
    EXPECT_NEAR(vertical, weight * std::cos(bank), 1e-6 * weight) << name;
    EXPECT_LT(std::abs(o.lateral_velocity), 1e-3) << name;
    EXPECT_LT(std::abs(o.position_y), 0.02) << name << ": the carcass deflects, the car does not slide";
    EXPECT_GT(o.roll_angle, 0.0) << name << ": the body leans downhill (right side down = positive roll)";
  }
}

// Without friction nothing holds it: the car slides down the bank at g sin(b) (to the right); the
// air is switched off (its side force on the sliding car would slow it by 0.2 %).
TEST(RoadBank, OnIceACarSlidesDownTheBankAtGSinB) {
  const double bank = std::atan(0.10);
  VehicleParameters parameters = preset("volvo_s90");
  parameters.aero.air_density = 0.0;
  Vehicle vehicle{parameters};
  vehicle.reset(0.0);
  VehicleInputs inputs;
  inputs.road.bank = bank;
  inputs.road.friction_coefficient = {0.0, 0.0, 0.0, 0.0};
  for (int i = 0; i < 1000; ++i) vehicle.step(inputs);
  EXPECT_NEAR(vehicle.outputs().lateral_velocity, -standard_gravity * std::sin(bank) * 1.0, 1e-9);
  EXPECT_NEAR(vehicle.outputs().lateral_acceleration, -standard_gravity * std::sin(bank), 1e-9);
}

// The bicycle model takes the bank too: driving straight with the wheel held, a car drifts downhill.
TEST(RoadBank, TheBicycleModelDriftsDownTheBank) {
  const VehicleParameters parameters = preset("bicycle_carsim");
  Vehicle level{parameters, 0.001, ModelKind::bicycle}, banked{parameters, 0.001, ModelKind::bicycle};
  level.reset(20.0);
  banked.reset(20.0);
  VehicleInputs inputs;
  level.step(inputs);
  inputs.road.bank = std::atan(0.05);
  for (int i = 0; i < 3000; ++i) banked.step(inputs);
  EXPECT_EQ(level.outputs().position_y, 0.0);
  EXPECT_LT(banked.outputs().position_y, -0.1);
}

// A bank and a split mu mirrored left/right give exactly the mirrored motion (the model is
// mirror-symmetric bit for bit, and the bank enters it as one odd term).
TEST(RoadBank, MirroredBankAndSplitMuGiveExactlyMirroredOutputs) {
  for (ModelKind kind : {ModelKind::two_track, ModelKind::bicycle}) {
    const VehicleParameters parameters = preset("b_segment");
    Vehicle a{parameters, 0.001, kind}, b{parameters, 0.001, kind};
    a.reset(25.0);
    b.reset(25.0);
    VehicleInputs left, right;
    left.road.bank = std::atan(0.04);
    right.road.bank = -left.road.bank;
    left.road.friction_coefficient = {0.3, 0.9, 0.3, 0.9};
    right.road.friction_coefficient = {0.9, 0.3, 0.9, 0.3};
    for (int i = 0; i < 4000; ++i) {
      left.master_cylinder_pressure = right.master_cylinder_pressure = i > 500 ? 60e5 : 0.0;
      a.step(left);
      b.step(right);
      ASSERT_EQ(a.outputs().yaw_rate, -b.outputs().yaw_rate) << i;
      ASSERT_EQ(a.outputs().position_y, -b.outputs().position_y) << i;
      ASSERT_EQ(a.outputs().vehicle_speed, b.outputs().vehicle_speed) << i;
    }
    if (kind == ModelKind::two_track) {
      EXPECT_GT(std::abs(a.outputs().heading), 0.01) << "split-mu braking should yaw the car";
    }
  }
}

}  // namespace
}  // namespace hilemu::emulator
