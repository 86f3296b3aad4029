// The 7-DOF two-track model against physics that can be stated without running it: the linear bicycle
// steady state, mirror symmetry, conservation when nothing dissipates, friction-limited braking,
// standstill, lift-off, brake hold on a grade and the split-mu yaw moment.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "emulator/tires/magic_formula_6_tire.hpp"
#include "emulator/vehicle.hpp"
#include "emulator/vehicle_input_sanitizer.hpp"
#include "tests/emulator/test_support.hpp"

namespace hilemu::emulator {
namespace {

using testing::preset;

struct SteadyState {
  double yaw_rate = 0.0, lateral_acceleration = 0.0, road_wheel_angle = 0.0, speed = 0.0;
};

// Constant steering-wheel angle at constant speed (speed held by the pedal) for 10 s; mean of the last second.
SteadyState steady_cornering(const VehicleParameters& parameters, ModelKind kind, double speed, double wheel_angle) {
  Vehicle vehicle{parameters, 0.001, kind};
  vehicle.reset(speed);
  VehicleInputs inputs;
  inputs.steering_wheel_angle = wheel_angle;
  SteadyState mean;
  const int steps = 10000, averaged = 1000;
  for (int i = 0; i < steps; ++i) {
    inputs.accelerator_pedal = testing::hold_speed_pedal(vehicle.outputs(), speed);
    vehicle.step(inputs);
    if (i >= steps - averaged) {
      const VehicleOutputs& o = vehicle.outputs();
      mean.yaw_rate += o.yaw_rate / averaged;
      mean.lateral_acceleration += o.lateral_acceleration / averaged;
      mean.road_wheel_angle +=
          0.5 * (o.road_wheel_angle[wheel::front_left] + o.road_wheel_angle[wheel::front_right]) / averaged;
      mean.speed += o.vehicle_speed / averaged;
    }
  }
  return mean;
}

class LinearRangeSteadyState : public ::testing::TestWithParam<std::tuple<std::string, ModelKind>> {};

// Acceptance 1: in the linear range (a_y ~ 0.1 m/s^2; seed 001's saturating tire bends from the origin
// on, so "linear" has to be small there) the steady yaw rate and lateral acceleration equal
// the bicycle result r = v*delta/(L + K*v^2), a_y = r*v, within 2 %, with delta the mean road-wheel angle
// the model reports (the column twists a little under the aligning torque) and K from the preset's
// linear tire stiffness.
TEST_P(LinearRangeSteadyState, YawRateAndLateralAccelerationMatchTheAnalyticBicycleWithin2Percent) {
  const auto& [name, kind] = GetParam();
  VehicleParameters parameters = preset(name);
  // The analytic bicycle has no rolling resistance; in the model the outer wheels, loaded more, roll
  // harder and add an understeering yaw moment (7 % on the tall Semar-T), so it is removed here.
  parameters.wheels.rolling_resistance_coefficient = 0.0;
  const double wheelbase = parameters.wheelbase();
  const double gradient = testing::understeer_gradient(parameters);
  for (double speed : {10.0, 20.0}) {
    const double target_yaw_rate = 0.1 / speed;
    const double road_angle = target_yaw_rate * (wheelbase + gradient * speed * speed) / speed;
    const SteadyState s = steady_cornering(parameters, kind, speed, road_angle * parameters.steering.ratio);
    const double expected = s.speed * s.road_wheel_angle / (wheelbase + gradient * s.speed * s.speed);
    EXPECT_NEAR(s.yaw_rate, expected, 0.02 * std::abs(expected)) << name << " at " << speed << " m/s";
    EXPECT_NEAR(s.lateral_acceleration, expected * s.speed, 0.02 * std::abs(expected * s.speed)) << name;
    // The deviations, in the test report (--gtest_output=json): the evidence for the acceptance list.
    const std::string at = "_at_" + std::to_string(static_cast<int>(speed)) + "_m_s_percent";
    RecordProperty("yaw_rate_error" + at, std::to_string(100.0 * (s.yaw_rate - expected) / expected));
    RecordProperty("lateral_acceleration_error" + at,
                   std::to_string(100.0 * (s.lateral_acceleration - expected * s.speed) / (expected * s.speed)));
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, LinearRangeSteadyState,
                         ::testing::Values(std::make_tuple("semar_t", ModelKind::two_track),
                                           std::make_tuple("b_segment", ModelKind::two_track),
                                           std::make_tuple("volvo_s90", ModelKind::two_track),
                                           std::make_tuple("bicycle_carsim", ModelKind::two_track),
                                           std::make_tuple("semar_t", ModelKind::bicycle),
                                           std::make_tuple("b_segment", ModelKind::bicycle),
                                           std::make_tuple("volvo_s90", ModelKind::bicycle),
                                           std::make_tuple("bicycle_carsim", ModelKind::bicycle)),
                         [](const auto& test_info) {
                           return std::get<0>(test_info.param) +
                                  (std::get<1>(test_info.param) == ModelKind::bicycle ? "_bicycle" : "_two_track");
                         });

bool bits_equal(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
// Exact equality that treats +0 and -0 as the same number (mirroring 0 gives -0).
bool exactly(double a, double b) { return a == b; }

// A left and a right manoeuvre are physically the same event; left/right sums are written so that the
// floating-point results are exact negatives, not merely close.
TEST(TwoTrackModel, MirroredSteeringGivesExactlyMirroredOutputs) {
  for (const char* name : {"semar_t", "volvo_s90", "b_segment"}) {
    const VehicleParameters parameters = preset(name);
    Vehicle left{parameters}, right{parameters};
    left.reset(20.0);
    right.reset(20.0);
    VehicleInputs to_left, to_right;
    for (int i = 0; i < 6000; ++i) {
      const double t = i * 0.001;
      const double angle = 1.5 * std::sin(2.0 * t) + (t > 3.0 ? 2.0 : 0.0);  // sine then a hard step
      to_left.steering_wheel_angle = angle;
      to_right.steering_wheel_angle = -angle;
      to_left.accelerator_pedal = to_right.accelerator_pedal = t < 2.0 ? 0.4 : 0.0;
      to_left.master_cylinder_pressure = to_right.master_cylinder_pressure = t > 4.5 ? 30e5 : 0.0;
      left.step(to_left);
      right.step(to_right);
      const VehicleOutputs& a = left.outputs();
      const VehicleOutputs& b = right.outputs();
      ASSERT_TRUE(exactly(a.yaw_rate, -b.yaw_rate)) << name << " step " << i;
      ASSERT_TRUE(exactly(a.lateral_acceleration, -b.lateral_acceleration)) << name << " step " << i;
      ASSERT_TRUE(exactly(a.position_y, -b.position_y)) << name << " step " << i;
      ASSERT_TRUE(exactly(a.heading, -b.heading)) << name << " step " << i;
      ASSERT_TRUE(exactly(a.roll_angle, -b.roll_angle)) << name << " step " << i;
      ASSERT_TRUE(exactly(a.vehicle_speed, b.vehicle_speed)) << name << " step " << i;
      ASSERT_TRUE(exactly(a.position_x, b.position_x)) << name << " step " << i;
      ASSERT_TRUE(exactly(a.pitch_angle, b.pitch_angle)) << name << " step " << i;
      ASSERT_TRUE(exactly(a.column_torque, -b.column_torque)) << name << " step " << i;
      ASSERT_TRUE(exactly(a.tire_vertical_force[wheel::front_left], b.tire_vertical_force[wheel::front_right]));
      ASSERT_TRUE(exactly(a.wheel_angular_speed[wheel::rear_left], b.wheel_angular_speed[wheel::rear_right]));
      ASSERT_TRUE(exactly(a.tire_lateral_force[wheel::rear_right], -b.tire_lateral_force[wheel::rear_left]));
      ASSERT_TRUE(exactly(a.slip_angle[wheel::front_left], -b.slip_angle[wheel::front_right]));
    }
  }
}

// The same for both models with a crosswind gust mirrored too (the wind turns into the vehicle frame
// through the mirrored heading, and the aerodynamic side force is odd in the air's sideslip).
TEST(TwoTrackModel, MirroredSteeringAndCrosswindGiveExactlyMirroredOutputsInBothModels) {
  for (ModelKind kind : {ModelKind::two_track, ModelKind::bicycle}) {
    const VehicleParameters parameters = preset("b_segment");
    Vehicle left{parameters, 0.001, kind}, right{parameters, 0.001, kind};
    left.reset(25.0);
    right.reset(25.0);
    VehicleInputs to_left, to_right;
    to_left.accelerator_pedal = to_right.accelerator_pedal = 0.3;
    for (int i = 0; i < 5000; ++i) {
      const double t = i * 0.001;
      const double angle = 0.6 * std::sin(3.0 * t);
      const double gust = t > 1.0 && t < 2.5 ? 12.0 : 0.0;  // m/s, from the right for the left-turning car
      to_left.steering_wheel_angle = angle;
      to_right.steering_wheel_angle = -angle;
      to_left.wind.velocity_y = gust;
      to_right.wind.velocity_y = -gust;
      left.step(to_left);
      right.step(to_right);
      const VehicleOutputs& a = left.outputs();
      const VehicleOutputs& b = right.outputs();
      const char* model = kind == ModelKind::bicycle ? "bicycle" : "two_track";
      ASSERT_TRUE(exactly(a.yaw_rate, -b.yaw_rate)) << model << " step " << i;
      ASSERT_TRUE(exactly(a.lateral_velocity, -b.lateral_velocity)) << model << " step " << i;
      ASSERT_TRUE(exactly(a.position_y, -b.position_y)) << model << " step " << i;
      ASSERT_TRUE(exactly(a.vehicle_speed, b.vehicle_speed)) << model << " step " << i;
      ASSERT_TRUE(exactly(a.aerodynamic_force_lateral, -b.aerodynamic_force_lateral)) << model << " step " << i;
      ASSERT_TRUE(exactly(a.aerodynamic_force_longitudinal, b.aerodynamic_force_longitudinal))
          << model << " step " << i;
      ASSERT_TRUE(exactly(a.self_aligning_torque, -b.self_aligning_torque)) << model << " step " << i;
    }
    EXPECT_GT(std::abs(left.outputs().position_y), 0.5) << "the manoeuvre should move the car sideways";
  }
}

TEST(TwoTrackModel, SameInputsGiveBitIdenticalOutputs) {
  const VehicleParameters parameters = preset("volvo_s90");
  Vehicle a{parameters}, b{parameters};
  a.reset(5.0);
  b.reset(5.0);
  VehicleInputs inputs;
  for (int i = 0; i < 3000; ++i) {
    inputs.accelerator_pedal = 0.7;
    inputs.steering_wheel_angle = 0.8 * std::sin(i * 0.003);
    a.step(inputs);
    b.step(inputs);
  }
  for (const OutputSignal& signal : output_signals()) {
    EXPECT_TRUE(bits_equal(signal.value(a.outputs()), signal.value(b.outputs()))) << signal.name;
  }
}

// The tire-level signals other layers ask for by name (hilemu scenario inputs --signals, CSV columns):
// slip ratio, slip angle, the three forces per wheel, each with its SI unit and reading its own field.
TEST(VehicleOutputs, TireLevelSignalsAreInTheTableByNamePerWheel) {
  VehicleOutputs outputs;
  outputs.slip_ratio = {0.01, 0.02, 0.03, 0.04};
  outputs.slip_angle = {0.11, 0.12, 0.13, 0.14};
  outputs.tire_longitudinal_force = {21.0, 22.0, 23.0, 24.0};
  outputs.tire_lateral_force = {31.0, 32.0, 33.0, 34.0};
  outputs.tire_vertical_force = {41.0, 42.0, 43.0, 44.0};
  const std::vector<std::pair<std::string, std::string>> families{{"slip_ratio", "-"},
                                                                  {"slip_angle", "rad"},
                                                                  {"tire_longitudinal_force", "N"},
                                                                  {"tire_lateral_force", "N"},
                                                                  {"tire_vertical_force", "N"}};
  const char* wheels[] = {"front_left", "front_right", "rear_left", "rear_right"};
  const PerWheel<double>* fields[] = {&outputs.slip_ratio, &outputs.slip_angle, &outputs.tire_longitudinal_force,
                                      &outputs.tire_lateral_force, &outputs.tire_vertical_force};
  for (std::size_t f = 0; f < families.size(); ++f) {
    for (std::size_t w = 0; w < 4; ++w) {
      const std::string name = families[f].first + "_" + wheels[w];
      const OutputSignal* found = nullptr;
      for (const OutputSignal& signal : output_signals()) {
        if (signal.name == name) found = &signal;
      }
      ASSERT_NE(found, nullptr) << name;
      EXPECT_EQ(found->unit, families[f].second) << name;
      EXPECT_EQ(found->value(outputs), (*fields[f])[w]) << name;
    }
  }
}

// Without rolling resistance, drag or grade nothing removes energy from a straight free-rolling car.
TEST(TwoTrackModel, FreeRollingWithoutLossesKeepsItsSpeed) {
  for (const char* name : {"semar_t", "volvo_s90", "b_segment"}) {
    VehicleParameters parameters = preset(name);
    parameters.wheels.rolling_resistance_coefficient = 0.0;
    parameters.aero.drag_coefficient = 0.0;
    Vehicle vehicle{parameters};
    vehicle.reset(30.0);
    VehicleInputs inputs;
    inputs.direction = DirectionRequest::neutral;
    for (int i = 0; i < 60000; ++i) vehicle.step(inputs);
    EXPECT_NEAR(vehicle.outputs().vehicle_speed, 30.0, 1e-9) << name;
    EXPECT_NEAR(vehicle.outputs().position_x, 30.0 * 60.0, 1e-6) << name;
  }
}

// The outputs after `steps` of coasting straight (neutral, no steering) from 80 km/h.
VehicleOutputs coasting_straight(const VehicleParameters& parameters, int steps) {
  Vehicle vehicle{parameters};
  vehicle.reset(80.0 / 3.6);
  VehicleInputs inputs;
  inputs.direction = DirectionRequest::neutral;
  for (int i = 0; i < steps; ++i) vehicle.step(inputs);
  return vehicle.outputs();
}

// A car on measured tires runs straight: the conicity and ply-steer shifts of a .tir file (here 3 % of
// the load as PVY1 and a 0.004 rad PHY1: 217 N per front tire at zero slip) cancel across each axle
// because the right wheels carry the mirror image of the file's left tire. Mounted unmirrored, all
// four push the same way: the car drifted 0.16 m and turned 0.42 deg in these 5 s.
TEST(TwoTrackModel, ACarOnAsymmetricMeasuredTiresRunsStraightWithTheOtherSideMirrored) {
  VehicleParameters parameters = preset("volvo_s90");
  ASSERT_EQ(parameters.tires.model, TireModelKind::magic_formula_6);
  MagicFormulaCoefficientSet measured = *parameters.tires.tir;
  measured.PHY1 = 0.004;
  measured.PVY1 = 0.03;
  parameters.tires.tir = std::make_shared<const MagicFormulaCoefficientSet>(measured);
  const VehicleOutputs outputs = coasting_straight(parameters, 5000);
  EXPECT_LT(std::abs(outputs.position_y), 1e-9) << "m after 5 s at 80 km/h";
  EXPECT_LT(std::abs(outputs.heading), 1e-12) << "rad";
  EXPECT_NEAR(outputs.tire_lateral_force[wheel::front_left], -outputs.tire_lateral_force[wheel::front_right], 1e-6)
      << "the axle's two tires push against each other";
  EXPECT_GT(std::abs(outputs.tire_lateral_force[wheel::front_left]), 50.0) << "N: the shift is there";
}

// Negative static camber leans each wheel's top towards the car, and a Magic Formula tire pushes
// towards the side it leans to (PKY6 < 0: 0.9 Fz per rad): both tires of an axle push inwards, equally,
// so the car still runs exactly straight while they preload the axle.
TEST(TwoTrackModel, NegativeStaticCamberPushesBothTiresOfAnAxleInwardsAndTheCarRunsStraight) {
  VehicleParameters parameters = preset("volvo_s90");
  parameters.suspension.static_camber_front = -1.0 * std::numbers::pi / 180.0;
  parameters.suspension.static_camber_rear = -1.5 * std::numbers::pi / 180.0;
  const VehicleOutputs outputs = coasting_straight(parameters, 3000);
  EXPECT_EQ(outputs.position_y, 0.0);
  EXPECT_EQ(outputs.heading, 0.0);
  EXPECT_DOUBLE_EQ(outputs.camber[wheel::front_left], 1.0 * std::numbers::pi / 180.0) << "ISO: top leaning right";
  EXPECT_DOUBLE_EQ(outputs.camber[wheel::rear_right], -1.5 * std::numbers::pi / 180.0);
  for (const std::size_t left : {wheel::front_left, wheel::rear_left}) {
    const double inward_left = -outputs.tire_lateral_force[left];  // towards the car: -y on the left
    const double inward_right = outputs.tire_lateral_force[left + 1];
    EXPECT_GT(inward_left, 0.0) << left;
    EXPECT_EQ(inward_left, inward_right) << left;
  }
  // 0.9 Fz per rad at about 5000 N: about 80 N at 1 deg (the carcass transmits the steady force).
  EXPECT_NEAR(-outputs.tire_lateral_force[wheel::front_left],
              0.9 * outputs.tire_vertical_force[wheel::front_left] * (std::numbers::pi / 180.0), 20.0);
}

// Roll camber: in a turn the body rolls outwards and a wheel that leans with it (roll camber > 0) leans
// its top out of the turn, so its camber thrust points out of the turn too. On the front axle that
// takes grip from the front: the car understeers more and yaws less at the same steering; on the rear
// axle it takes grip from the rear: the car yaws more.
TEST(TwoTrackModel, RollCamberOnTheFrontAxleAddsUndersteerAndOnTheRearTakesItAway) {
  const VehicleParameters upright = preset("volvo_s90");
  VehicleParameters front = upright, rear = upright;
  front.suspension.roll_camber_front = 0.8;
  rear.suspension.roll_camber_rear = 0.8;
  const double speed = 20.0, wheel_angle = 0.6;  // about 4 m/s^2
  const SteadyState base = steady_cornering(upright, ModelKind::two_track, speed, wheel_angle);
  const SteadyState with_front = steady_cornering(front, ModelKind::two_track, speed, wheel_angle);
  const SteadyState with_rear = steady_cornering(rear, ModelKind::two_track, speed, wheel_angle);
  EXPECT_GT(base.lateral_acceleration, 3.0);
  EXPECT_LT(with_front.yaw_rate, 0.99 * base.yaw_rate);
  EXPECT_GT(with_rear.yaw_rate, 1.01 * base.yaw_rate);
  std::printf("yaw rate at %.2f m/s^2: upright %.5f, front roll camber 0.8 %.5f, rear %.5f rad/s\n",
              base.lateral_acceleration, base.yaw_rate, with_front.yaw_rate, with_rear.yaw_rate);
}

// tires.aligning_torque = "tir": the kingpin torque is each front tire's own MF 6.1 aligning moment (the
// shipped file's: a pneumatic trail of R0 QDZ1 = 4.2 cm at zero slip, falling with slip angle) plus the
// caster trail, instead of the preset's trail model. In steady cornering the carcass has settled, so the
// torque the steering feels is the formula's moment at the wheels' slip, load and camber.
TEST(TwoTrackModel, AligningTorqueFromTheTirFileIsTheFrontTiresOwnMomentAboutTheKingpins) {
  VehicleParameters from_trail = preset("volvo_s90");
  VehicleParameters from_tir = from_trail;
  from_tir.tires.aligning_torque = AligningTorqueSource::tir;
  const auto cornering = [](const VehicleParameters& parameters) {
    Vehicle vehicle{parameters, 0.001, ModelKind::two_track};
    const double speed = 20.0;
    vehicle.reset(speed);
    VehicleInputs inputs;
    inputs.steering_wheel_angle = 0.6;  // about 4 m/s^2 to the left
    for (int i = 0; i < 8000; ++i) {
      inputs.accelerator_pedal = testing::hold_speed_pedal(vehicle.outputs(), speed);
      vehicle.step(inputs);
    }
    return vehicle.outputs();
  };
  const VehicleOutputs trail = cornering(from_trail), tir = cornering(from_tir);
  const MagicFormula6Tire tire{from_tir.tires};
  double expected = 0.0;
  for (const std::size_t i : {wheel::front_left, wheel::front_right}) {
    TireInput input =
        TireInput::from_slip(tir.slip_ratio[i], std::tan(tir.slip_angle[i]), tir.tire_vertical_force[i], 1.0);
    input.camber = tir.camber[i];
    TireAligning aligning;
    tire.evaluate_with_aligning(input, i, aligning);
    expected += from_tir.tires.mechanical_trail * tir.tire_lateral_force[i] - aligning.aligning_moment;
  }
  EXPECT_GT(tir.lateral_acceleration, 3.0);
  EXPECT_NEAR(tir.self_aligning_torque, expected, 0.01 * std::abs(expected));
  // Both restore the turn (positive: steers the wheels right), of the same order: the trail model's
  // pneumatic trail falls linearly with utilisation (5 cm at none, about 3 cm at this 0.4), the file's
  // less so in this range (about 3.9 cm at the front wheels' 2-3 deg), so its torque is the larger here.
  // (The output is what the torque sensor's feel comes from: an EPS tuned on one will feel the other.)
  EXPECT_GT(tir.self_aligning_torque, 0.0);
  EXPECT_GT(trail.self_aligning_torque, 0.0);
  EXPECT_GT(tir.self_aligning_torque, 0.5 * trail.self_aligning_torque);
  EXPECT_LT(tir.self_aligning_torque, 1.5 * trail.self_aligning_torque);
  std::printf("kingpin torque at %.2f m/s^2: trail model %.1f N m, .tir MF 6.1 moment %.1f N m\n",
              tir.lateral_acceleration, trail.self_aligning_torque, tir.self_aligning_torque);
}

// Locked wheels slide: the whole vehicle's weight times mu decelerates it (plus drag and rolling
// resistance, removed here). Dugoff presets: a locked Dugoff tire gives exactly mu*Fz. (The saturating
// tire of seed 001 reaches mu*Fz only asymptotically, the Magic Formula's sliding value is below its
// peak: those are covered in tire_model_test.cpp.)
TEST(TwoTrackModel, LockedWheelBrakingDeceleratesAtMuG) {
  for (const char* name : {"semar_t", "bicycle_carsim"}) {
    VehicleParameters parameters = preset(name);
    parameters.wheels.rolling_resistance_coefficient = 0.0;
    parameters.aero.drag_coefficient = 0.0;
    for (double mu : {0.3, 0.8}) {
      Vehicle vehicle{parameters, 0.001, ModelKind::two_track};
      vehicle.reset(25.0);
      VehicleInputs inputs;
      inputs.esc.active = true;
      inputs.esc.brake_pressure = {1e8, 1e8, 1e8, 1e8};  // clipped to the preset's maximum: wheels lock
      inputs.road.friction_coefficient = {mu, mu, mu, mu};
      double sum = 0.0;
      int samples = 0;
      for (int i = 0; i < 8000 && vehicle.outputs().vehicle_speed > 2.0; ++i) {
        vehicle.step(inputs);
        if (i > 500) {
          sum += vehicle.outputs().longitudinal_acceleration;
          ++samples;
          EXPECT_LT(vehicle.outputs().slip_ratio[wheel::front_left], -0.99) << "the wheel must stay locked";
        }
      }
      ASSERT_GT(samples, 100);
      EXPECT_NEAR(-sum / samples, mu * standard_gravity, 0.02 * mu * standard_gravity) << name << " mu " << mu;
      RecordProperty(std::string{name} + "_mu_" + std::to_string(mu).substr(0, 3) + "_deceleration_over_mu_g",
                     std::to_string(-sum / samples / (mu * standard_gravity)));
    }
  }
}

// Brake to a stop, then stand 60 s with and without the brake: the car stays where it stopped
// (only the tire and brake compliance relax, by millimetres), every state finite, no oscillation left.
TEST(TwoTrackModel, StandingSixtySecondsAtZeroSpeedStaysAtZero) {
  for (const char* name : {"semar_t", "volvo_s90", "b_segment"}) {
    const VehicleParameters parameters = preset(name);
    Vehicle vehicle{parameters};
    vehicle.reset(15.0);
    VehicleInputs inputs;
    inputs.master_cylinder_pressure = 40e5;
    while (vehicle.outputs().vehicle_speed > 1e-3 && vehicle.time() < 20.0) vehicle.step(inputs);
    const double stop_position = vehicle.outputs().position_x;
    double lowest = stop_position, highest = stop_position;
    for (int i = 0; i < 60000; ++i) {
      inputs.master_cylinder_pressure = i < 30000 ? 40e5 : 0.0;  // last 30 s released on level ground
      vehicle.step(inputs);
      const VehicleOutputs& o = vehicle.outputs();
      for (const OutputSignal& signal : output_signals()) ASSERT_TRUE(std::isfinite(signal.value(o))) << signal.name;
      lowest = std::min(lowest, o.position_x);
      highest = std::max(highest, o.position_x);
    }
    const VehicleOutputs& o = vehicle.outputs();
    EXPECT_LT(std::abs(o.vehicle_speed), 1e-6) << name;
    EXPECT_LT(std::abs(o.wheel_angular_speed[wheel::rear_left]), 1e-5) << name;
    EXPECT_LT(std::abs(o.yaw_rate), 1e-12) << name;
    // The tire and brake compliance release the braking force's deflection: centimetres, once.
    EXPECT_GT(lowest, stop_position - 0.05) << name << ": rolled back after stopping";
    EXPECT_LT(highest, stop_position + 0.05) << name;
    RecordProperty(std::string{name} + "_movement_after_stop_m", std::to_string(highest - lowest));
    RecordProperty(std::string{name} + "_final_speed_m_s", std::to_string(o.vehicle_speed));
  }
}

TEST(TwoTrackModel, StartsFromStandstillWithoutNanOrChatter) {
  const VehicleParameters parameters = preset("semar_t");
  Vehicle vehicle{parameters};
  vehicle.reset(0.0);
  VehicleInputs inputs;
  for (int i = 0; i < 1000; ++i) vehicle.step(inputs);  // standing, nothing applied
  EXPECT_EQ(vehicle.outputs().vehicle_speed, 0.0);
  inputs.accelerator_pedal = 0.5;
  double previous = 0.0;
  int decreases = 0;
  for (int i = 0; i < 3000; ++i) {
    vehicle.step(inputs);
    const double speed = vehicle.outputs().vehicle_speed;
    ASSERT_TRUE(std::isfinite(speed));
    if (speed < previous - 1e-6) ++decreases;
    previous = speed;
  }
  EXPECT_GT(previous, 3.0);
  EXPECT_LT(decreases, 20) << "speed should rise monotonically from standstill, not chatter";
}

// A violent step steer on a grippy surface (mu 1.5 > the narrow Semar-T's rigid lift-off limit
// g*t/(2h) = 1.18 g) lifts the inner wheels: the load reaches zero, never goes negative, and a lifted
// wheel makes no tire force.
TEST(TwoTrackModel, WheelLiftOffGivesZeroLoadNeverNegative) {
  const VehicleParameters parameters = preset("semar_t");
  Vehicle vehicle{parameters};
  vehicle.reset(60.0 / 3.6);
  VehicleInputs inputs;
  inputs.road.friction_coefficient = {1.5, 1.5, 1.5, 1.5};
  bool lifted = false;
  for (int i = 0; i < 4000; ++i) {
    inputs.steering_wheel_angle = i > 200 ? 4.0 : 0.0;
    vehicle.step(inputs);
    const VehicleOutputs& o = vehicle.outputs();
    for (std::size_t w = 0; w < wheel::count; ++w) {
      ASSERT_GE(o.tire_vertical_force[w], 0.0);
      if (o.tire_vertical_force[w] == 0.0) {
        lifted = true;
        EXPECT_EQ(o.tire_lateral_force[w], 0.0);
        EXPECT_EQ(o.tire_longitudinal_force[w], 0.0);
      }
    }
  }
  EXPECT_TRUE(lifted) << "the manoeuvre should lift a wheel of this preset";
}

struct BodyExtremes {
  double roll = 0.0, pitch = 0.0, travel = 0.0, lowest_load = 1e30;  // rad, rad, m (|max|), N
  bool lifted_wheel_made_force = false;
};

// A violent step steer (or full braking) held for 6 s, speed held by the pedal.
BodyExtremes hard_manoeuvre(const VehicleParameters& parameters, double steering, double pressure, double mu) {
  Vehicle vehicle{parameters};
  vehicle.reset(50.0 / 3.6);
  VehicleInputs inputs;
  inputs.road.friction_coefficient = {mu, mu, mu, mu};
  BodyExtremes extremes;
  for (int i = 0; i < 6000; ++i) {
    inputs.steering_wheel_angle = i > 200 ? steering : 0.0;
    inputs.master_cylinder_pressure = i > 200 ? pressure : 0.0;
    inputs.accelerator_pedal = pressure > 0.0 ? 0.0 : testing::hold_speed_pedal(vehicle.outputs(), 50.0 / 3.6);
    vehicle.step(inputs);
    const VehicleOutputs& o = vehicle.outputs();
    extremes.roll = std::max(extremes.roll, std::abs(o.roll_angle));
    extremes.pitch = std::max(extremes.pitch, std::abs(o.pitch_angle));
    for (std::size_t w = 0; w < wheel::count; ++w) {
      extremes.travel = std::max(extremes.travel, std::abs(o.suspension_travel[w]));
      extremes.lowest_load = std::min(extremes.lowest_load, o.tire_vertical_force[w]);
      if (o.tire_vertical_force[w] == 0.0 && (o.tire_lateral_force[w] != 0.0 || o.tire_longitudinal_force[w] != 0.0)) {
        extremes.lifted_wheel_made_force = true;
      }
    }
  }
  return extremes;
}

VehicleParameters without_stops(VehicleParameters parameters) {
  SuspensionParameters& s = parameters.suspension;
  s.bump_travel_front = s.bump_travel_rear = s.rebound_travel_front = s.rebound_travel_rear = 10.0;  // out of reach
  return parameters;
}

// Seed 000 Table 1 taken literally (CG 0.885 m above ground on a 1.3 m track, springs only) lifts its
// inner wheels at 4 m/s^2; past lift-off nothing but the suspension's linear roll stiffness resisted
// the roll, which reached 50-70 deg. The bump and rebound stops end the travel: the body can then only
// roll further on the stops and tires (in series), a few degrees. The load of a lifted wheel stays
// exactly zero, never negative, and it makes no force. (The model has no rollover: such a car, beyond
// its static stability factor g*t/(2h) = 0.73 g, would tip over in reality; the model keeps it on its
// outer wheels with the roll the stops allow - docs/model.md section 6.)
TEST(TwoTrackModel, BumpAndReboundStopsBoundTheRollPastLiftOff) {
  VehicleParameters parameters = preset("semar_t");
  parameters.chassis.cg_height = 0.885;
  parameters.suspension.anti_roll_bar_front = parameters.suspension.anti_roll_bar_rear = 0.0;
  const BodyExtremes free = hard_manoeuvre(without_stops(parameters), -4.0, 0.0, 1.5);
  const BodyExtremes stopped = hard_manoeuvre(parameters, -4.0, 0.0, 1.5);
  EXPECT_GT(free.roll, 40.0 * std::numbers::pi / 180.0) << "without stops the roll runs away past lift-off";
  EXPECT_LT(stopped.roll, 16.0 * std::numbers::pi / 180.0);
  // The stop (250 kN/m) compresses at most under the whole car's weight: 6 cm beyond its 8 cm.
  EXPECT_LT(stopped.travel, parameters.suspension.bump_travel_front + parameters.total_mass() * standard_gravity /
                                                                          parameters.suspension.travel_stop_stiffness);
  EXPECT_EQ(stopped.lowest_load, 0.0) << "the manoeuvre must lift a wheel";
  EXPECT_FALSE(stopped.lifted_wheel_made_force);
}

// Full braking on a grippy road pitches the soft Semar-T (18 kN/m corners, pitch axis on the ground)
// into its front bump stops: the dive ends there instead of growing with the deceleration.
TEST(TwoTrackModel, BumpStopsBoundTheDiveUnderFullBraking) {
  const VehicleParameters parameters = preset("semar_t");
  const BodyExtremes free = hard_manoeuvre(without_stops(parameters), 0.0, parameters.brakes.max_pressure, 1.2);
  const BodyExtremes stopped = hard_manoeuvre(parameters, 0.0, parameters.brakes.max_pressure, 1.2);
  // As above: the stop compresses at most under the whole car's weight.
  const double bound = parameters.suspension.bump_travel_front +
                       parameters.total_mass() * standard_gravity / parameters.suspension.travel_stop_stiffness;
  EXPECT_GT(free.travel, bound) << "without stops the dive exceeds the travel";
  EXPECT_LT(stopped.pitch, 0.8 * free.pitch);
  EXPECT_LT(stopped.travel, bound);
  EXPECT_GE(stopped.lowest_load, 0.0);
  EXPECT_FALSE(stopped.lifted_wheel_made_force);
}

TEST(TwoTrackModel, BrakeHoldsAStoppedCarOnAFifteenPercentGradeWithoutReversing) {
  for (const char* name : {"semar_t", "volvo_s90"}) {
    const VehicleParameters parameters = preset(name);
    Vehicle vehicle{parameters};
    vehicle.reset(5.0);  // driving uphill, then braking to a stop
    VehicleInputs inputs;
    inputs.road.grade = std::atan(0.15);
    inputs.master_cylinder_pressure = 30e5;
    while (vehicle.outputs().vehicle_speed > 1e-3 && vehicle.time() < 10.0) vehicle.step(inputs);
    const double stop_position = vehicle.outputs().position_x;
    double lowest = stop_position, settled = 0.0;
    for (int i = 0; i < 30000; ++i) {
      vehicle.step(inputs);
      lowest = std::min(lowest, vehicle.outputs().position_x);
      if (i == 10000) settled = vehicle.outputs().position_x;
    }
    // Only the compliance of tires and brakes gives way (a few centimetres), then nothing moves.
    EXPECT_GT(lowest, stop_position - 0.04) << name << ": the brake let the car roll back";
    EXPECT_NEAR(vehicle.outputs().position_x, settled, 1e-6) << name << ": creeping on the grade";
    EXPECT_LT(std::abs(vehicle.outputs().vehicle_speed), 1e-9) << name;
    // Released: the car now rolls downhill, as it must.
    inputs.master_cylinder_pressure = 0.0;
    inputs.direction = DirectionRequest::neutral;
    for (int i = 0; i < 2000; ++i) vehicle.step(inputs);
    EXPECT_LT(vehicle.outputs().vehicle_speed, -1.0) << name;
  }
}

TEST(TwoTrackModel, ParkLockHoldsOnAGrade) {
  const VehicleParameters parameters = preset("b_segment");
  Vehicle vehicle{parameters};
  vehicle.reset(0.0);
  VehicleInputs inputs;
  inputs.road.grade = -std::atan(0.10);
  inputs.direction = DirectionRequest::park;
  for (int i = 0; i < 20000; ++i) vehicle.step(inputs);
  EXPECT_LT(std::abs(vehicle.outputs().position_x), 0.02);
  EXPECT_LT(std::abs(vehicle.outputs().vehicle_speed), 1e-9);
}

// Split-mu braking: the high-friction (left) side brakes harder, so the car yaws towards it (left, +).
TEST(TwoTrackModel, SplitMuBrakingYawsTowardsTheHighFrictionSide) {
  const VehicleParameters parameters = preset("volvo_s90");
  Vehicle vehicle{parameters};
  vehicle.reset(25.0);
  VehicleInputs inputs;
  inputs.master_cylinder_pressure = 80e5;
  inputs.road.friction_coefficient = {0.9, 0.2, 0.9, 0.2};
  for (int i = 0; i < 500; ++i) vehicle.step(inputs);
  const VehicleOutputs& o = vehicle.outputs();
  EXPECT_GT(o.yaw_rate, 0.01);
  EXPECT_LT(o.tire_longitudinal_force[wheel::front_left], o.tire_longitudinal_force[wheel::front_right]);
}

TEST(TwoTrackModel, EscPressureRequestsReplaceTheDriverPressureOnlyWhileActive) {
  const VehicleParameters parameters = preset("semar_t");
  Vehicle vehicle{parameters};
  vehicle.reset(20.0);
  VehicleInputs inputs;
  inputs.master_cylinder_pressure = 20e5;
  inputs.esc.brake_pressure = {0.0, 50e5, 0.0, 0.0};
  for (int i = 0; i < 300; ++i) vehicle.step(inputs);
  EXPECT_NEAR(vehicle.outputs().brake_pressure[wheel::front_right], 20e5, 1e3);  // inactive: driver pressure
  inputs.esc.active = true;
  for (int i = 0; i < 300; ++i) vehicle.step(inputs);
  EXPECT_NEAR(vehicle.outputs().brake_pressure[wheel::front_right], 50e5, 1e3);
  EXPECT_NEAR(vehicle.outputs().brake_pressure[wheel::front_left], 0.0, 1e3);  // replaced, not added
  EXPECT_LT(vehicle.outputs().yaw_rate, 0.0) << "braking the right front yaws the car right";
}

TEST(TwoTrackModel, NonFiniteInputsDoNotReachTheStates) {
  const VehicleParameters parameters = preset("b_segment");
  Vehicle vehicle{parameters};
  vehicle.reset(10.0);
  VehicleInputs inputs;
  inputs.accelerator_pedal = std::nan("");
  inputs.master_cylinder_pressure = std::numeric_limits<double>::infinity();
  inputs.steering_wheel_angle = std::nan("");
  inputs.road.friction_coefficient[0] = std::nan("");
  inputs.road.grade = std::nan("");
  for (int i = 0; i < 1000; ++i) vehicle.step(inputs);
  for (const OutputSignal& signal : output_signals())
    EXPECT_TRUE(std::isfinite(signal.value(vehicle.outputs()))) << signal.name;
}

// Finite but beyond any car (a unit mistake: a steering-wheel angle of 1e8 deg, 1e300 N*m): clamped to
// emulator::input_limits, so the states stay finite where 1e8 deg gave NaN within 0.2 s.
TEST(TwoTrackModel, InputsBeyondWhatACarCanHaveAreClampedAndTheStatesStayFinite) {
  const VehicleParameters parameters = preset("semar_t");
  for (const SteeringInputMode mode : {SteeringInputMode::wheel_angle, SteeringInputMode::driver_torque}) {
    Vehicle vehicle{parameters};
    vehicle.reset(14.0);
    VehicleInputs inputs;
    inputs.steering_mode = mode;
    inputs.steering_wheel_angle = 1.7e6;
    inputs.driver_steering_torque = 1e300;
    inputs.eps.active = true;
    inputs.eps.assist_torque = -1e300;
    inputs.master_cylinder_pressure = 1e300;
    for (int i = 0; i < 2000; ++i) vehicle.step(inputs);
    for (const OutputSignal& signal : output_signals()) {
      EXPECT_TRUE(std::isfinite(signal.value(vehicle.outputs()))) << signal.name;
    }
    EXPECT_LE(std::abs(vehicle.outputs().steering_wheel_angle), input_limits::steering_wheel_angle + 1e-9);
  }
  VehicleInputs far;
  far.steering_wheel_angle = -1e9;
  EXPECT_EQ(sanitize_inputs(far).steering_wheel_angle, -input_limits::steering_wheel_angle);
  far.steering_wheel_angle = std::nan("");
  EXPECT_TRUE(std::isnan(sanitize_inputs(far).steering_wheel_angle))
      << "a NaN angle is left for the steering system, which keeps the angle it has";
}

TEST(TwoTrackModel, LongStepsAreSplitIntoStableSubsteps) {
  const VehicleParameters parameters = preset("semar_t");
  Vehicle fine{parameters, 0.001}, coarse{parameters, 0.01};
  fine.reset(0.0);
  coarse.reset(0.0);
  VehicleInputs inputs;
  inputs.accelerator_pedal = 0.6;
  for (int i = 0; i < 5000; ++i) fine.step(inputs);
  for (int i = 0; i < 500; ++i) coarse.step(inputs);
  EXPECT_NEAR(coarse.time(), 5.0, 1e-12);
  EXPECT_NEAR(coarse.outputs().vehicle_speed, fine.outputs().vehicle_speed, 0.01);
}

TEST(TwoTrackModel, StepSizeOutsideTheSupportedRangeIsRefused) {
  const VehicleParameters parameters = preset("semar_t");
  EXPECT_THROW(Vehicle(parameters, 0.0), std::invalid_argument);
  EXPECT_THROW(Vehicle(parameters, 0.05), std::invalid_argument);
  EXPECT_THROW(Vehicle(parameters, std::nan("")), std::invalid_argument);
}

TEST(VehicleOutputs, SignalTableNamesEveryFieldOnceWithAUnit) {
  std::set<std::string_view> names;
  for (const OutputSignal& signal : output_signals()) {
    EXPECT_TRUE(names.insert(signal.name).second) << signal.name;
    EXPECT_FALSE(signal.unit.empty()) << signal.name;
  }
  EXPECT_EQ(names.size(), 1u + 4 * 3 + 10 + 4 + 3 + 5 + 4 * 9 + 2 + 2);
  VehicleOutputs outputs;
  outputs.tire_vertical_force[wheel::rear_right] = 1234.5;
  outputs.gear = 3;
  bool found_force = false, found_gear = false;
  for (const OutputSignal& signal : output_signals()) {
    if (signal.name == "tire_vertical_force_rear_right") found_force = signal.value(outputs) == 1234.5;
    if (signal.name == "gear") found_gear = signal.value(outputs) == 3.0;
  }
  EXPECT_TRUE(found_force);
  EXPECT_TRUE(found_gear);
}

}  // namespace
}  // namespace hilemu::emulator

namespace hilemu::emulator {
namespace {

// The integrator must stay stable over the whole speed range and step range: 250 km/h with a lane
// change, at 1 ms and at the coarsest 10 ms step, and a launch from standstill at 0.1 ms.
TEST(TwoTrackModel, StableFromStandstillTo250KilometresPerHourAtEveryStepSize) {
  for (const char* name : {"volvo_s90", "semar_t", "b_segment"}) {
    for (double step : {0.0001, 0.001, 0.01}) {
      Vehicle vehicle{testing::preset(name), step};
      vehicle.reset(250.0 / 3.6);
      VehicleInputs inputs;
      const int steps = static_cast<int>(8.0 / step);
      double peak_yaw_rate = 0.0;
      for (int i = 0; i < steps; ++i) {
        const double t = i * step;
        inputs.steering_wheel_angle = t > 1.0 && t < 2.5 ? 0.1 * std::sin(2.0 * 3.14159 * (t - 1.0) / 1.5) : 0.0;
        inputs.accelerator_pedal = testing::hold_speed_pedal(vehicle.outputs(), 250.0 / 3.6);
        vehicle.step(inputs);
        peak_yaw_rate = std::max(peak_yaw_rate, std::abs(vehicle.outputs().yaw_rate));
      }
      const VehicleOutputs& o = vehicle.outputs();
      for (const OutputSignal& signal : output_signals())
        ASSERT_TRUE(std::isfinite(signal.value(o))) << name << " " << signal.name;
      EXPECT_LT(std::abs(o.yaw_rate), 0.005) << name << " dt " << step << ": the lane change must settle";
      EXPECT_GT(peak_yaw_rate, 0.01) << name << " dt " << step;
      EXPECT_GT(o.vehicle_speed, 50.0) << name << " dt " << step;
    }
    Vehicle launch{testing::preset(name), 0.0001};
    launch.reset(0.0);
    VehicleInputs inputs;
    inputs.accelerator_pedal = 1.0;
    for (int i = 0; i < 20000; ++i) launch.step(inputs);
    EXPECT_GT(launch.outputs().vehicle_speed, 2.0) << name;
  }
}

}  // namespace
}  // namespace hilemu::emulator
