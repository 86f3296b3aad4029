// The speed-tracking driver on the real vehicle models: it tracks a ramp, its integral removes the
// steady error the resistances leave, its anti-windup keeps a long saturation from overshooting, and
// it maps a negative demand to the brakes.

#include "emulator/manoeuvres/speed_controller.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "emulator/manoeuvres/metrics.hpp"
#include "emulator/manoeuvres/runner.hpp"
#include "emulator/parameter_loader.hpp"

namespace hilemu::emulator::manoeuvres {
namespace {

Recording straight_run(const std::string& preset, double initial_speed, Profile target, double duration,
                       const SpeedControllerSettings& controller) {
  Manoeuvre manoeuvre;
  manoeuvre.initial_speed = initial_speed;
  Phase phase;
  phase.name = "run";
  phase.duration = duration;
  phase.longitudinal = SpeedTracking{std::move(target)};
  manoeuvre.phases.push_back(std::move(phase));
  RunSettings settings;
  settings.speed_controller = controller;
  return run_manoeuvre(manoeuvre, load_preset(preset), settings);
}

double largest_error(const Recording& recording, double from, double to) {
  double error = 0.0;
  for (std::size_t i = 0; i < recording.size(); ++i) {
    if (recording.time[i] < from || recording.time[i] > to) continue;
    error = std::max(error, std::abs(recording.target_speed[i] - recording.speed[i]));
  }
  return error;
}

TEST(SpeedController, TracksAOneMetrePerSecondSquaredRampWithTheSeed001Gains) {
  const Recording run = straight_run("b_segment", 10.0, Profile::piecewise_linear({{2.0, 10.0}, {12.0, 20.0}}), 20.0,
                                     SpeedControllerSettings::seed001());
  EXPECT_LT(largest_error(run, 4.0, 12.0), 0.3) << "ramp tracking error (m/s)";
  EXPECT_LT(largest_error(run, 17.0, 20.0), 0.1) << "error after the ramp (m/s)";
}

// Rolling resistance and drag need ~90 N·m at the wheels at 20 m/s: proportional action alone would
// leave 90/150 = 0.6 m/s of error; the integral must take it to zero.
TEST(SpeedController, IntegralRemovesTheSteadyErrorOfTheResistancesWithoutFeedForward) {
  SpeedControllerSettings controller = SpeedControllerSettings::seed001();
  controller.feedforward = false;
  const Recording run = straight_run("b_segment", 20.0, Profile::constant(20.0), 60.0, controller);
  EXPECT_GT(largest_error(run, 2.0, 6.0), 0.2) << "the test needs a visible initial droop";
  EXPECT_LT(largest_error(run, 50.0, 60.0), 0.05);
}

// A 10 m/s step of the target keeps the pedal at 100 % for seconds. Without anti-windup the integral
// grows all that time and carries the speed ~2.5 m/s past the target; with it what remains is the
// ordinary PI overshoot of the seed 001 gains (~0.5 m/s, the integral gathered on the approach).
TEST(SpeedController, AntiWindupPreventsOvershootAfterALongSaturation) {
  auto overshoot = [](bool anti_windup) {
    SpeedControllerSettings controller = SpeedControllerSettings::seed001();
    controller.anti_windup = anti_windup;
    controller.feedforward = false;
    const Recording run = straight_run("semar_t", 10.0, Profile::ramp(1.0, 0.0, 10.0, 20.0), 30.0, controller);
    double saturated = 0.0;
    for (double pedal : run.accelerator_pedal) saturated += pedal >= 1.0 ? run.step_size : 0.0;
    EXPECT_GT(saturated, 2.0) << "the pedal must saturate for a while";
    return maximum(run.time, run.speed, {0, run.size()}).value - 20.0;
  };
  const double with = overshoot(true);
  const double without = overshoot(false);
  EXPECT_LT(with, 0.6) << "m/s above the target with anti-windup";
  EXPECT_GT(without, 3.0 * with) << "without anti-windup the overshoot must be clearly larger";
}

TEST(SpeedController, SlowingDownUsesTheBrakesAndReleasesThePedal) {
  const VehicleParameters parameters = load_preset("volvo_s90");
  Vehicle vehicle{parameters};
  vehicle.reset(25.0);
  vehicle.step(VehicleInputs{});
  SpeedController controller{parameters, SpeedControllerSettings::seed001()};
  controller.reset(vehicle.outputs(), {});
  const PedalCommand command = controller.update(15.0, -5.0, vehicle.outputs(), vehicle.step_size());
  EXPECT_EQ(command.accelerator_pedal, 0.0);
  EXPECT_GT(command.master_cylinder_pressure, 0.0);
  EXPECT_LE(command.master_cylinder_pressure, parameters.brakes.max_pressure);
}

TEST(SpeedController, PercentOutputOfSeed002IsClampedToPlusMinusOneHundred) {
  const VehicleParameters parameters = load_preset("b_segment");
  Vehicle vehicle{parameters};
  vehicle.reset(10.0);
  vehicle.step(VehicleInputs{});
  SpeedController controller{parameters, SpeedControllerSettings::seed002()};
  controller.reset(vehicle.outputs(), {});
  const PedalCommand up = controller.update(40.0, 0.0, vehicle.outputs(), vehicle.step_size());
  EXPECT_EQ(up.accelerator_pedal, 1.0);
  EXPECT_EQ(controller.applied_demand(), 100.0);
  EXPECT_GT(controller.demand(), 100.0);
  SpeedController braking{parameters, SpeedControllerSettings::seed002()};
  braking.reset(vehicle.outputs(), {});
  const PedalCommand down = braking.update(0.0, 0.0, vehicle.outputs(), vehicle.step_size());
  EXPECT_EQ(down.master_cylinder_pressure, parameters.brakes.max_pressure);
}

// Handing over from an open-loop phase must not jump the actuators.
TEST(SpeedController, ResetIsBumpless) {
  const VehicleParameters parameters = load_preset("semar_t");
  Vehicle vehicle{parameters};
  vehicle.reset(15.0);
  VehicleInputs inputs;
  inputs.accelerator_pedal = 0.3;
  vehicle.step(inputs);
  SpeedController controller{parameters, SpeedControllerSettings::seed001()};
  controller.reset(vehicle.outputs(), {0.3, 0.0});
  const PedalCommand next =
      controller.update(vehicle.outputs().vehicle_speed, 0.0, vehicle.outputs(), vehicle.step_size());
  EXPECT_NEAR(next.accelerator_pedal, 0.3, 0.01);
}

}  // namespace
}  // namespace hilemu::emulator::manoeuvres
