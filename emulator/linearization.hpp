#pragma once
// Linearisation of seed 003's dynamic bicycle model for MPC design (seed 003 sections 4-5):
//   x = [vy, vx, psi, r, Y, X] (seed order: y_dot, x_dot, phi, phi_dot, Y, X),  u = [delta_f]
//   x_dot = f(x, u)  ->  A = df/dx, B = df/du at an operating point,
//   discretised with the seed's forward Euler (A_d = I + T*A, B_d = T*B) and, exactly, by zero-order hold.

#include <Eigen/Core>

#include "emulator/bicycle_model.hpp"

namespace hilemu::emulator {

using BicycleStateVector = Eigen::Matrix<double, 6, 1>;
using BicycleSystemMatrix = Eigen::Matrix<double, 6, 6>;
using BicycleInputMatrix = Eigen::Matrix<double, 6, 1>;

namespace bicycle_state {
inline constexpr int lateral_velocity = 0;
inline constexpr int longitudinal_velocity = 1;
inline constexpr int heading = 2;
inline constexpr int yaw_rate = 3;
inline constexpr int position_y = 4;
inline constexpr int position_x = 5;
}  // namespace bicycle_state

// seed 003's nonlinear (small-angle tire) model, zero longitudinal slip: the s-function's equations.
BicycleStateVector bicycle_dynamics(const BicycleConstants& constants, const BicycleStateVector& state, double steer);

struct LinearModel {
  BicycleStateVector operating_state;  // steady cornering at the requested speed and steer, heading 0
  double operating_steer = 0.0;        // rad, road-wheel angle
  BicycleSystemMatrix a;               // continuous
  BicycleInputMatrix b;
};

struct DiscreteModel {
  double step = 0.0;  // s
  BicycleSystemMatrix a;
  BicycleInputMatrix b;
};

// Analytic Jacobians at the steady state for `speed` (m/s, > 0) and road-wheel angle `steer` (rad).
LinearModel linearize_bicycle(const BicycleConstants& constants, double speed, double steer);
// Jacobians at an arbitrary point.
LinearModel linearize_bicycle_at(const BicycleConstants& constants, const BicycleStateVector& state, double steer);
DiscreteModel discretize_euler(const LinearModel& model, double step);            // seed 003 section 5
DiscreteModel discretize_zero_order_hold(const LinearModel& model, double step);  // exact for piecewise-constant u

}  // namespace hilemu::emulator
