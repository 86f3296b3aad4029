#include "emulator/steering_system.hpp"

#include <cmath>

#include "emulator/portable_math.hpp"

namespace hilemu::emulator {
SteeringSystem::SteeringSystem(const SteeringParameters& parameters)
    : parameters_(parameters), inverse_ratio_(1.0 / parameters.ratio) {}

SteeringCommand SteeringSystem::command(const VehicleInputs& inputs, const SteeringState& state, double step_size,
                                        double vehicle_speed) const {
  SteeringCommand command;
  command.mode = inputs.steering_mode;
  if (command.mode == SteeringInputMode::wheel_angle) {
    const double target = std::isfinite(inputs.steering_wheel_angle) ? inputs.steering_wheel_angle : state.wheel_angle;
    command.wheel_rate = (target - state.wheel_angle) / step_size;
  } else {
    command.driver_torque = std::isfinite(inputs.driver_steering_torque) ? inputs.driver_steering_torque : 0.0;
  }
  command.external_assist = inputs.eps.active;
  command.assist_torque = std::isfinite(inputs.eps.assist_torque) ? inputs.eps.assist_torque : 0.0;
  // seed 001 eq. (2.2): f(v) = exp(-alpha*v)
  command.assist_factor =
      parameters_.assist_gain * portable::exp(-parameters_.assist_speed_decay * std::abs(vehicle_speed));
  return command;
}

void SteeringSystem::ackermann(double angle, double wheelbase, double track, double& left, double& right,
                               double& left_gain, double& right_gain) const {
  const double factor = parameters_.ackermann_factor;
  if (factor == 0.0) {
    left = right = angle;
    left_gain = right_gain = 1.0;
    return;
  }
  // tan(delta_i) = L*tan(delta) / (L -+ f*(t/2)*tan(delta)): the inner wheel turns more.
  const double tangent = portable::tan(angle);
  const double offset = factor * 0.5 * track * tangent;
  const double left_tangent = wheelbase * tangent / (wheelbase - offset);
  const double right_tangent = wheelbase * tangent / (wheelbase + offset);
  left = portable::atan(left_tangent);
  right = portable::atan(right_tangent);
  const double secant_squared = 1.0 + tangent * tangent;
  const double left_denominator = wheelbase - offset;
  const double right_denominator = wheelbase + offset;
  left_gain = wheelbase * wheelbase * secant_squared /
              ((left_denominator * left_denominator) * (1.0 + left_tangent * left_tangent));
  right_gain = wheelbase * wheelbase * secant_squared /
               ((right_denominator * right_denominator) * (1.0 + right_tangent * right_tangent));
}

}  // namespace hilemu::emulator
