// volvo_s90 on its Magic Formula 6.1 tires: load sensitivity makes it understeer, and a limited-slip
// or locked differential gets it off a split-mu start that the open ones cannot.

#include <gtest/gtest.h>

#include <algorithm>

#include "emulator/manoeuvres/scenarios.hpp"
#include "emulator/parameter_loader.hpp"

namespace hilemu::emulator::manoeuvres {
namespace {

double metric(const ScenarioResult& result, const std::string& name) {
  const Metric* found = result.summary.find(name);
  if (!found) throw std::logic_error("no metric " + name);
  return found->value;
}

double front_slip_max(const ScenarioResult& result) {
  double high = 0.0;
  for (std::size_t wheel : {wheel::front_left, wheel::front_right})
    for (double slip : result.recording.slip_ratio[wheel]) high = std::max(high, slip);
  return high;
}

ScenarioResult run(const std::string& scenario, const VehicleParameters& parameters, const OptionValues& options) {
  return run_scenario(*find_scenario(scenario), parameters, RunSettings{}, options);
}

// With cornering stiffness falling per newton of load (MF PKY2), the front axle (56 % of the weight,
// the larger share of the roll stiffness) loses more of it than the rear: the road-wheel understeer
// gradient is clearly positive. The seed's Magic Formula (stiffness proportional to load) is nearly
// neutral; on this run (default radius, speed-end 60 km/h) 0.011 deg/(m/s^2) against 0.053 for MF 6.1.
TEST(TractionAndBalance, LoadSensitiveTiresMakeTheS90Understeer) {
  const VehicleParameters s90 = load_preset("volvo_s90");
  ASSERT_EQ(s90.tires.model, TireModelKind::magic_formula_6);
  const OptionValues options{{"speed-end", 60.0}};
  const double mf6 = metric(run("steady_state_circular", s90, options), "understeer_gradient_road_wheel");
  VehicleParameters seed = s90;
  seed.tires.model = TireModelKind::magic_formula;
  const double mf = metric(run("steady_state_circular", seed, options), "understeer_gradient_road_wheel");
  EXPECT_GT(mf6, 0.04) << "deg/(m/s^2)";
  EXPECT_GT(mf6, 2.0 * mf);
}

// Split mu (left 1.0, right 0.2) from rest: with open differentials the right wheels spin and the car
// barely moves; a limited-slip or locked axle sends the torque to the gripping side.
TEST(TractionAndBalance, LimitedSlipAndLockedDifferentialsLaunchOnSplitMuWhereOpenOnesSpin) {
  const OptionValues split{{"mu", 1.0}, {"mu-right", 0.2}, {"speed-end", 60.0}, {"duration", 20.0}};
  VehicleParameters s90 = load_preset("volvo_s90");
  ASSERT_EQ(s90.powertrain.differential.front.kind, DifferentialKind::open) << "the production car";
  const ScenarioResult open = run("acceleration_0_100", s90, split);
  for (AxleDifferentialParameters* axle : {&s90.powertrain.differential.front, &s90.powertrain.differential.rear}) {
    *axle = {DifferentialKind::limited_slip, 3.0, 100.0};
  }
  const ScenarioResult limited = run("acceleration_0_100", s90, split);
  for (AxleDifferentialParameters* axle : {&s90.powertrain.differential.front, &s90.powertrain.differential.rear}) {
    axle->kind = DifferentialKind::locked;
  }
  const ScenarioResult locked = run("acceleration_0_100", s90, split);
  EXPECT_GT(front_slip_max(open), 10.0) << "open: the low-mu wheel spins up";
  EXPECT_LT(front_slip_max(limited), 0.5 * front_slip_max(open));
  const double open_time = metric(open, "acceleration_time");
  const double limited_time = metric(limited, "acceleration_time");
  const double locked_time = metric(locked, "acceleration_time");
  EXPECT_LT(limited_time, 0.6 * open_time) << "s to 60 km/h";
  EXPECT_LT(locked_time, limited_time) << "a spool uses all the grip of the high-mu side";
}

}  // namespace
}  // namespace hilemu::emulator::manoeuvres
