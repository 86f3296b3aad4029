#include "emulator/linearization.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include "emulator/portable_math.hpp"

namespace hilemu::emulator {

BicycleStateVector bicycle_dynamics(const BicycleConstants& c, const BicycleStateVector& x, double steer) {
  using namespace bicycle_state;
  const double vy = x[lateral_velocity], vx = x[longitudinal_velocity], psi = x[heading], r = x[yaw_rate];
  const double front = 2.0 * c.cornering_front, rear = 2.0 * c.cornering_rear;
  const double alpha_front = steer - (vy + c.front * r) / vx;
  const double alpha_rear = -(vy - c.rear * r) / vx;
  BicycleStateVector rate;
  rate[lateral_velocity] = -vx * r + (front * alpha_front + rear * alpha_rear) / c.mass;
  rate[longitudinal_velocity] = vy * r - front * steer * alpha_front / c.mass;
  rate[heading] = r;
  rate[yaw_rate] = (c.front * front * alpha_front - c.rear * rear * alpha_rear) / c.yaw_inertia;
  rate[position_y] = vx * portable::sin(psi) + vy * portable::cos(psi);
  rate[position_x] = vx * portable::cos(psi) - vy * portable::sin(psi);
  return rate;
}

LinearModel linearize_bicycle_at(const BicycleConstants& c, const BicycleStateVector& x, double steer) {
  using namespace bicycle_state;
  const double vy = x[lateral_velocity], vx = x[longitudinal_velocity], psi = x[heading], r = x[yaw_rate];
  if (!(std::abs(vx) > 0.0)) throw std::invalid_argument("the bicycle model cannot be linearised at vx = 0");
  const double front = 2.0 * c.cornering_front, rear = 2.0 * c.cornering_rear;
  const double m = c.mass, iz = c.yaw_inertia, a = c.front, b = c.rear;
  const double alpha_front = steer - (vy + a * r) / vx;
  const double vx2 = vx * vx;
  // partial derivatives of the slip angles
  const double df_dvy = -1.0 / vx, df_dr = -a / vx, df_dvx = (vy + a * r) / vx2;
  const double dr_dvy = -1.0 / vx, dr_dr = b / vx, dr_dvx = (vy - b * r) / vx2;

  LinearModel model;
  model.operating_state = x;
  model.operating_steer = steer;
  BicycleSystemMatrix& A = model.a;
  A.setZero();
  A(lateral_velocity, lateral_velocity) = (front * df_dvy + rear * dr_dvy) / m;
  A(lateral_velocity, longitudinal_velocity) = -r + (front * df_dvx + rear * dr_dvx) / m;
  A(lateral_velocity, yaw_rate) = -vx + (front * df_dr + rear * dr_dr) / m;
  A(longitudinal_velocity, lateral_velocity) = r - front * steer * df_dvy / m;
  A(longitudinal_velocity, longitudinal_velocity) = -front * steer * df_dvx / m;
  A(longitudinal_velocity, yaw_rate) = vy - front * steer * df_dr / m;
  A(heading, yaw_rate) = 1.0;
  A(yaw_rate, lateral_velocity) = (a * front * df_dvy - b * rear * dr_dvy) / iz;
  A(yaw_rate, longitudinal_velocity) = (a * front * df_dvx - b * rear * dr_dvx) / iz;
  A(yaw_rate, yaw_rate) = (a * front * df_dr - b * rear * dr_dr) / iz;
  A(position_y, lateral_velocity) = portable::cos(psi);
  A(position_y, longitudinal_velocity) = portable::sin(psi);
  A(position_y, heading) = vx * portable::cos(psi) - vy * portable::sin(psi);
  A(position_x, lateral_velocity) = -portable::sin(psi);
  A(position_x, longitudinal_velocity) = portable::cos(psi);
  A(position_x, heading) = -vx * portable::sin(psi) - vy * portable::cos(psi);

  BicycleInputMatrix& B = model.b;
  B.setZero();
  B[lateral_velocity] = front / m;
  B[longitudinal_velocity] = -front * (alpha_front + steer) / m;
  B[yaw_rate] = a * front / iz;
  return model;
}

LinearModel linearize_bicycle(const BicycleConstants& c, double speed, double steer) {
  if (!(speed > 0.0)) throw std::invalid_argument("the bicycle model is linearised for forward speed > 0");
  // Steady cornering: solve the lateral and yaw equations (linear in vy, r) for the given steer.
  const double front = 2.0 * c.cornering_front, rear = 2.0 * c.cornering_rear;
  const double a = c.front, b = c.rear, m = c.mass, iz = c.yaw_inertia, v = speed;
  Eigen::Matrix2d M;
  M << -(front + rear) / (m * v), -v - (a * front - b * rear) / (m * v), (b * rear - a * front) / (iz * v),
      -(a * a * front + b * b * rear) / (iz * v);
  const Eigen::Vector2d rhs{-front * steer / m, -a * front * steer / iz};
  const Eigen::Vector2d steady = M.partialPivLu().solve(rhs);
  BicycleStateVector x = BicycleStateVector::Zero();
  x[bicycle_state::lateral_velocity] = steady[0];
  x[bicycle_state::longitudinal_velocity] = v;
  x[bicycle_state::yaw_rate] = steady[1];
  return linearize_bicycle_at(c, x, steer);
}

DiscreteModel discretize_euler(const LinearModel& model, double step) {
  DiscreteModel discrete;
  discrete.step = step;
  discrete.a = BicycleSystemMatrix::Identity() + step * model.a;
  discrete.b = step * model.b;
  return discrete;
}

DiscreteModel discretize_zero_order_hold(const LinearModel& model, double step) {
  // exp([[A, B], [0, 0]] * T) = [[A_d, B_d], [0, I]]
  Eigen::Matrix<double, 7, 7> augmented = Eigen::Matrix<double, 7, 7>::Zero();
  augmented.topLeftCorner<6, 6>() = model.a * step;
  augmented.topRightCorner<6, 1>() = model.b * step;
  const Eigen::Matrix<double, 7, 7> exponential = augmented.exp();
  DiscreteModel discrete;
  discrete.step = step;
  discrete.a = exponential.topLeftCorner<6, 6>();
  discrete.b = exponential.topRightCorner<6, 1>();
  return discrete;
}

}  // namespace hilemu::emulator
