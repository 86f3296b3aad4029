#pragma once
// ISO 7401 and ISO 4138 specify some inputs by the response they produce ("the steering-wheel angle
// that gives 4 m/s² steady-state lateral acceleration at 80 km/h"). This finds that angle with short
// constant-speed, constant-steer runs of the same model: a linear probe, then secant steps.

#include "emulator/manoeuvres/runner.hpp"

namespace hilemu::emulator::manoeuvres {

struct SteeringCalibration {
  double steering_wheel_angle = 0.0;  // rad
  double lateral_acceleration = 0.0;  // m/s², steady state reached with it
  bool converged = false;             // within 1 % (or 0.02 m/s²) of the target
  int runs = 0;
};

// `target` is signed (negative = right turn); `speed` in m/s. Never throws for an unreachable target:
// returns the best angle found with converged = false.
SteeringCalibration steering_for_lateral_acceleration(const VehicleParameters& parameters, const RunSettings& settings,
                                                      const RoadConditions& road, double speed, double target);

}  // namespace hilemu::emulator::manoeuvres
