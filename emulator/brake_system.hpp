#pragma once
// Brake hydraulics and friction. Wheel pressure follows its target (driver master-cylinder pressure,
// or the ESC request while the ESC is active) through a first-order lag; each brake is a friction
// element that sticks: below its capacity it is a stiff torsional spring-damper anchored where the
// wheel stopped, so a braked car stands still on a grade instead of creeping or rocking, and a brake
// can never drive a wheel backwards.

#include <algorithm>

#include "emulator/vehicle_inputs.hpp"
#include "emulator/vehicle_parameters.hpp"
#include "emulator/wheel.hpp"

namespace hilemu::emulator {

class BrakeSystem {
 public:
  BrakeSystem(const BrakeParameters& parameters, double step_size);

  void reset();
  // One step of the hydraulics towards the pressures `inputs` ask for.
  void update(const VehicleInputs& inputs);
  const PerWheel<double>& pressure() const { return pressure_; }
  // Friction torque capacity (N·m) of each brake at the current pressure.
  double capacity(std::size_t wheel_index) const { return gain_[wheel_index] * pressure_[wheel_index]; }

 private:
  BrakeParameters parameters_;
  PerWheel<double> gain_{};
  double smoothing_ = 1.0;  // 1 - exp(-step/tau)
  PerWheel<double> pressure_{};
};

// Torque (N·m, acting on the wheel) of a brake with hold deflection `deflection` (rad) on a wheel
// turning at `speed` (rad/s): the spring-damper, limited to +-capacity.
inline double brake_torque(double deflection, double speed, double capacity, double stiffness, double damping) {
  return -std::clamp(stiffness * deflection + damping * speed, -capacity, capacity);
}

// Rate of the hold deflection: follows the wheel while sticking, frozen while slipping.
inline double brake_deflection_rate(double deflection, double speed, double capacity, double stiffness) {
  const double spring = stiffness * deflection;
  const bool slipping = (spring >= capacity && speed > 0.0) || (spring <= -capacity && speed < 0.0);
  return slipping ? 0.0 : speed;
}

}  // namespace hilemu::emulator
