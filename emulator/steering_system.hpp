#pragma once
// Steering column and rack (seed 001 eqs. 2.1-2.4, as a dynamic torque balance): the steering wheel
// and the lower column are joined by the torsion bar, whose torque is what an EPS torque sensor (and
// the driver) feels. The lower column carries the EPS assist, friction, damping and the tires'
// aligning torque divided by the steering ratio; the road-wheel angle is its angle over the ratio.
// In wheel_angle mode the steering-wheel angle is imposed; in driver_torque mode it is a state.

#include <cmath>

#include "emulator/vehicle_inputs.hpp"
#include "emulator/vehicle_parameters.hpp"

namespace hilemu::emulator {

struct SteeringState {
  double wheel_angle = 0.0;   // rad, steering wheel
  double wheel_rate = 0.0;    // rad/s
  double column_angle = 0.0;  // rad, lower column (in steering-wheel units)
  double column_rate = 0.0;   // rad/s
};

// Held over one step.
struct SteeringCommand {
  SteeringInputMode mode = SteeringInputMode::wheel_angle;
  double wheel_rate = 0.0;       // rad/s, imposed rate in wheel_angle mode
  double driver_torque = 0.0;    // N·m, driver_torque mode
  bool external_assist = false;  // an EPS ECU's request replaces the built-in assist
  double assist_torque = 0.0;    // N·m, the request
  double assist_factor = 0.0;    // K_a * exp(-alpha*|v|), seed 001 eqs. (2.1), (2.2)
};

struct SteeringTorques {
  double torsion_bar = 0.0;  // N·m
  double assist = 0.0;       // N·m
};

inline constexpr double steering_friction_smoothing_speed = 0.05;  // rad/s, Coulomb friction regularisation

class SteeringSystem {
 public:
  explicit SteeringSystem(const SteeringParameters& parameters);

  SteeringCommand command(const VehicleInputs& inputs, const SteeringState& state, double step_size,
                          double vehicle_speed) const;
  // Time derivative of the state; `kingpin_torque` is the aligning torque of both front tires about
  // their kingpins (N·m, positive turns the wheels right).
  SteeringTorques derivative(const SteeringState& state, const SteeringCommand& command, double kingpin_torque,
                             SteeringState& rate) const;

  // The column's four states stand in a model's state vector in SteeringState's order from index
  // `first`: the same bookkeeping for both models.
  template <typename Vector>
  static SteeringState state_in(const Vector& x, int first) {
    return {x[first], x[first + 1], x[first + 2], x[first + 3]};
  }
  // derivative() on the states of `x`, writing their rates into `rate` at the same indices.
  template <typename Vector>
  SteeringTorques derivative_in(const Vector& x, int first, const SteeringCommand& command, double kingpin_torque,
                                Vector& rate) const {
    SteeringState state_rate;
    const SteeringTorques torques = derivative(state_in(x, first), command, kingpin_torque, state_rate);
    rate[first] = state_rate.wheel_angle;
    rate[first + 1] = state_rate.wheel_rate;
    rate[first + 2] = state_rate.column_angle;
    rate[first + 3] = state_rate.column_rate;
    return torques;
  }
  // Before a step: its command; in wheel_angle mode the steering-wheel rate state is the ramp's rate.
  template <typename Vector>
  SteeringCommand begin_step(const VehicleInputs& inputs, Vector& x, int first, double step_size,
                             double vehicle_speed) const {
    const SteeringCommand step_command = command(inputs, state_in(x, first), step_size, vehicle_speed);
    if (step_command.mode == SteeringInputMode::wheel_angle) x[first + 1] = step_command.wheel_rate;
    return step_command;
  }
  // After a step in wheel_angle mode the steering-wheel angle is exactly the requested one (a
  // non-finite request keeps the previous angle).
  template <typename Vector>
  static void end_step(const SteeringCommand& step_command, const VehicleInputs& inputs, Vector& x, int first) {
    if (step_command.mode == SteeringInputMode::wheel_angle && std::isfinite(inputs.steering_wheel_angle)) {
      x[first] = inputs.steering_wheel_angle;
    }
  }

  double road_wheel_angle(double column_angle) const { return column_angle * inverse_ratio_; }
  // Left and right road-wheel angles for the mean angle `angle`, with the Ackermann factor, and their
  // derivatives with respect to `angle`. Mirror-exact: left(-a) == -right(a).
  void ackermann(double angle, double wheelbase, double track, double& left, double& right, double& left_gain,
                 double& right_gain) const;
  double ratio() const { return parameters_.ratio; }

 private:
  SteeringParameters parameters_;
  double inverse_ratio_ = 0.0;
};

// Inline: called once per RK stage.
inline SteeringTorques SteeringSystem::derivative(const SteeringState& state, const SteeringCommand& command,
                                                  double kingpin_torque, SteeringState& rate) const {
  SteeringTorques torques;
  const double wheel_rate = command.mode == SteeringInputMode::wheel_angle ? command.wheel_rate : state.wheel_rate;
  torques.torsion_bar = parameters_.torsion_bar_stiffness * (state.wheel_angle - state.column_angle) +
                        parameters_.torsion_bar_damping * (wheel_rate - state.column_rate);
  // Built-in assist: seed 001 eq. (2.1) read as a boost curve on the torsion-bar torque (the seed's
  // reference driver torque is not defined), scaled by f(v) of eq. (2.2).
  // The built-in law also damps the column actively, as production EPS controllers do (the torsion-bar
  // mode would otherwise ring at 10-15 Hz); an external ECU is responsible for its own damping.
  torques.assist = command.external_assist
                       ? command.assist_torque
                       : command.assist_factor * torques.torsion_bar - parameters_.assist_damping * state.column_rate;
  const double friction = parameters_.column_friction * state.column_rate /
                          (std::abs(state.column_rate) + steering_friction_smoothing_speed);
  // seed 001 eq. (2.3) as the column's torque balance: T_driver + T_assist - T_fric - T_align
  rate.column_angle = state.column_rate;
  rate.column_rate = (torques.torsion_bar + torques.assist - friction - parameters_.column_damping * state.column_rate -
                      kingpin_torque * inverse_ratio_) /
                     parameters_.column_inertia;
  if (command.mode == SteeringInputMode::wheel_angle) {
    rate.wheel_angle = command.wheel_rate;
    rate.wheel_rate = 0.0;
  } else {
    rate.wheel_angle = state.wheel_rate;
    rate.wheel_rate =
        (command.driver_torque - torques.torsion_bar - parameters_.steering_wheel_damping * state.wheel_rate) /
        parameters_.steering_wheel_inertia;
  }
  return torques;
}

}  // namespace hilemu::emulator
