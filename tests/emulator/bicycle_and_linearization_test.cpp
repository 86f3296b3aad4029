// Seed 003's bicycle model and its linearisation: the analytic Jacobians must agree with finite
// differences of the nonlinear model, and the discretisations with their definitions.

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Eigenvalues>

#include "emulator/linearization.hpp"
#include "tests/emulator/test_support.hpp"

namespace hilemu::emulator {
namespace {

BicycleConstants carsim() { return bicycle_constants(testing::preset("bicycle_carsim")); }

TEST(BicycleConstants, CarsimPresetCarriesSeed003Numbers) {
  const BicycleConstants c = carsim();
  EXPECT_DOUBLE_EQ(c.mass, 1270.0);
  EXPECT_DOUBLE_EQ(c.yaw_inertia, 1536.7);
  EXPECT_DOUBLE_EQ(c.front, 1.015);
  EXPECT_DOUBLE_EQ(c.rear, 1.895);
  EXPECT_DOUBLE_EQ(c.cornering_front, 66900.0);
  EXPECT_DOUBLE_EQ(c.cornering_rear, 62700.0);
}

TEST(Linearization, SteadyStateOperatingPointIsAnEquilibriumOfTheLateralAndYawEquations) {
  const LinearModel model = linearize_bicycle(carsim(), 20.0, 0.02);
  const BicycleStateVector rate = bicycle_dynamics(carsim(), model.operating_state, 0.02);
  EXPECT_NEAR(rate[bicycle_state::lateral_velocity], 0.0, 1e-9);
  EXPECT_NEAR(rate[bicycle_state::yaw_rate], 0.0, 1e-9);
}

TEST(Linearization, AnalyticJacobiansMatchCentralFiniteDifferencesOfTheNonlinearModel) {
  const BicycleConstants c = carsim();
  for (double speed : {5.0, 16.7, 40.0}) {
    for (double steer : {0.0, 0.03}) {
      BicycleStateVector x = linearize_bicycle(c, speed, steer).operating_state;
      x[bicycle_state::heading] = 0.4;  // exercise the pose rows away from zero heading
      const LinearModel model = linearize_bicycle_at(c, x, steer);
      for (int j = 0; j < 6; ++j) {
        const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
        BicycleStateVector plus = x, minus = x;
        plus[j] += h;
        minus[j] -= h;
        const BicycleStateVector column =
            (bicycle_dynamics(c, plus, steer) - bicycle_dynamics(c, minus, steer)) / (2.0 * h);
        for (int i = 0; i < 6; ++i) {
          EXPECT_NEAR(model.a(i, j), column[i], 1e-5 * std::max(1.0, std::abs(column[i])))
              << "A(" << i << "," << j << ") at " << speed << " m/s";
        }
      }
      const double h = 1e-7;
      const BicycleStateVector b = (bicycle_dynamics(c, x, steer + h) - bicycle_dynamics(c, x, steer - h)) / (2.0 * h);
      for (int i = 0; i < 6; ++i)
        EXPECT_NEAR(model.b[i], b[i], 1e-5 * std::max(1.0, std::abs(b[i]))) << "B(" << i << ")";
    }
  }
}

TEST(Linearization, DiscretisationsFollowTheirDefinitions) {
  const LinearModel model = linearize_bicycle(carsim(), 16.7, 0.01);
  const DiscreteModel euler = discretize_euler(model, 0.05);
  EXPECT_TRUE(euler.a.isApprox(BicycleSystemMatrix::Identity() + 0.05 * model.a));
  EXPECT_TRUE(euler.b.isApprox(0.05 * model.b));
  // For a short step, ZOH and Euler agree to first order; ZOH of a stable lateral mode stays inside the
  // unit circle where coarse Euler may not.
  const DiscreteModel fine = discretize_zero_order_hold(model, 1e-4);
  const BicycleSystemMatrix step_a = 1e-4 * model.a;
  EXPECT_LT((fine.a - (BicycleSystemMatrix::Identity() + step_a + 0.5 * step_a * step_a)).norm(), 1e-8);
  const DiscreteModel coarse = discretize_zero_order_hold(model, 0.05);
  Eigen::Matrix2d lateral;
  lateral << coarse.a(0, 0), coarse.a(0, 3), coarse.a(3, 0), coarse.a(3, 3);
  for (const auto& eigenvalue : lateral.eigenvalues()) EXPECT_LT(std::abs(eigenvalue), 1.0);
}

TEST(Linearization, StableUndersteeringCarHasLateralEigenvaluesInTheLeftHalfPlane) {
  const LinearModel model = linearize_bicycle(carsim(), 30.0, 0.0);
  Eigen::Matrix2d lateral;
  lateral << model.a(0, 0), model.a(0, 3), model.a(3, 0), model.a(3, 3);
  for (const auto& eigenvalue : lateral.eigenvalues()) EXPECT_LT(eigenvalue.real(), 0.0);
}

TEST(BicycleModel, StandsStillAndHoldsOnAGradeWithTheBrake) {
  const VehicleParameters parameters = testing::preset("bicycle_carsim");
  Vehicle vehicle{parameters};
  vehicle.reset(0.0);
  VehicleInputs inputs;
  inputs.road.grade = 0.1;
  inputs.master_cylinder_pressure = 30e5;
  for (int i = 0; i < 60000; ++i) vehicle.step(inputs);
  EXPECT_LT(std::abs(vehicle.outputs().vehicle_speed), 1e-9);
  EXPECT_LT(std::abs(vehicle.outputs().position_x), 0.02);
}

}  // namespace
}  // namespace hilemu::emulator
