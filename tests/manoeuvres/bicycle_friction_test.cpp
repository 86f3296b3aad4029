// The bicycle model (seed 003, linear tires) bounded by the road: each axle's force lies within its
// friction circle mu Fz, so no manoeuvre gets more out of the road than mu times the weight, whatever
// the brake pressure, the pedal or the steering asks (docs/model.md section 11).

#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "emulator/manoeuvres/scenarios.hpp"
#include "emulator/parameter_loader.hpp"

namespace hilemu::emulator::manoeuvres {
namespace {

ScenarioResult run(const std::string& scenario, const OptionValues& options) {
  const ScenarioDefinition* definition = find_scenario(scenario);
  if (!definition) throw std::logic_error("no scenario " + scenario);
  return run_scenario(*definition, load_preset("bicycle_carsim"), RunSettings{}, options);
}

double largest_magnitude(const std::vector<double>& series) {
  double largest = 0.0;
  for (double value : series) largest = std::max(largest, std::abs(value));
  return largest;
}

// Full pressure (150 bar, twice what the front tires could take on a dry road) from 100 km/h: the
// tires give at most mu m g, the air adds its drag (largest at the initial speed), nothing else
// decelerates the car. Before the bound the bicycle reached 21.6 m/s^2 on mu 0.3 and 0.8 alike.
TEST(BicycleFriction, FullBrakingDeceleratesAtMostMuGPlusTheDragOverTheMass) {
  const VehicleParameters parameters = load_preset("bicycle_carsim");
  const double v0 = 100.0 / 3.6;
  const double drag = 0.5 * parameters.aero.air_density * parameters.aero.drag_coefficient *
                      parameters.aero.frontal_area * v0 * v0 / parameters.total_mass();
  for (double mu : {0.3, 0.8}) {
    const ScenarioResult result = run("braking_100_0", {{"mu", mu}});
    const double peak = largest_magnitude(result.recording.longitudinal_acceleration);
    EXPECT_LE(peak, mu * standard_gravity + drag) << "mu " << mu;
    // ... and the brakes are strong enough to use the road: the peak is the bound, not far below it.
    EXPECT_GE(peak, 0.95 * mu * standard_gravity) << "mu " << mu;
  }
}

// ISO 4138 circle with the speed ramped until the car cannot hold it: the lateral acceleration stops
// at mu g (2 % for the air's side force on the car sliding out at the end). Before the bound a mu 0.3
// circle reached 10.2 m/s^2.
TEST(BicycleFriction, CircleLateralAccelerationSaturatesAtMuG) {
  for (double mu : {0.3, 0.8}) {
    const ScenarioResult result = run("steady_state_circular", {{"mu", mu}});
    const double peak = largest_magnitude(result.recording.lateral_acceleration);
    EXPECT_LE(peak, 1.02 * mu * standard_gravity) << "mu " << mu;
    EXPECT_GE(peak, 0.95 * mu * standard_gravity) << "mu " << mu;
  }
}

// Full pedal from rest: a front-wheel-drive car pushes with at most mu times its front axle load
// (the static share plus the transfer to the rear, which only lowers it), so on ice it accelerates
// about ten times slower than on a dry road. Before the bound mu 0.1 accelerated like mu 1.
TEST(BicycleFriction, LaunchOnIceIsBoundedByTheFrontAxleFriction) {
  const VehicleParameters parameters = load_preset("bicycle_carsim");
  const double front_share =
      parameters.chassis.cg_to_rear_axle / (parameters.chassis.cg_to_front_axle + parameters.chassis.cg_to_rear_axle);
  const ScenarioResult ice = run("acceleration_0_100", {{"mu", 0.1}});
  const ScenarioResult dry = run("acceleration_0_100", {{"mu", 1.0}});
  const double peak_ice = largest_magnitude(ice.recording.longitudinal_acceleration);
  EXPECT_LE(peak_ice, 0.1 * standard_gravity * front_share * 1.001);
  EXPECT_LT(peak_ice, 0.2 * largest_magnitude(dry.recording.longitudinal_acceleration));
}

// Split mu under the bicycle: an axle carries the mean of its two wheels' friction (the sum of its
// tires' mu Fz/2), so 0.2 left and 0.8 right brakes like 0.5 everywhere.
TEST(BicycleFriction, SplitMuBrakesWithTheMeanFrictionOfEachAxle) {
  const ScenarioResult split = run("braking_100_0", {{"mu", 0.2}, {"mu-right", 0.8}});
  const ScenarioResult uniform = run("braking_100_0", {{"mu", 0.5}});
  EXPECT_LE(largest_magnitude(split.recording.longitudinal_acceleration), 0.5 * standard_gravity + 0.3);
  EXPECT_NEAR(largest_magnitude(split.recording.longitudinal_acceleration),
              largest_magnitude(uniform.recording.longitudinal_acceleration), 1e-9);
}

}  // namespace
}  // namespace hilemu::emulator::manoeuvres
