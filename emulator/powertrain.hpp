#pragma once
// Drive torque at the wheels from the accelerator pedal: an EV motor (torque and power limited) or an
// engine map + automatic gearbox + final drive (seed 002 section 2.2), split front/rear by the layout.
// Evaluated once per step (zero-order hold, like a real torque controller); the driveline inertia it
// reports is coupled to the driven wheels inside the step (seed 002 eq. 2.7, see two_track_model.cpp).

#include "emulator/vehicle_inputs.hpp"
#include "emulator/vehicle_parameters.hpp"
#include "emulator/wheel.hpp"

namespace hilemu::emulator {

struct DriveCommand {
  double wheel_torque = 0.0;       // N·m, total torque the driveline delivers at wheel speed
  double driveline_inertia = 0.0;  // kg·m^2, engine/motor + gearbox inertia reflected to wheel speed
  PerWheel<double> share{};        // fraction of the driveline torque each wheel gets (sums to 1)
  int gear = 0;                    // -1 reverse, 0 neutral/park, 1.. forward
  double engine_speed = 0.0;       // rad/s, engine (idle when declutched) or motor
  bool park_lock = false;          // the driven wheels are held by the park lock
};

class Powertrain {
 public:
  explicit Powertrain(const PowertrainParameters& parameters);

  void reset(double wheel_speed);
  // `wheel_speeds` at the start of the step; advances the gearbox state by `step_size`.
  DriveCommand update(const PerWheel<double>& wheel_speeds, double accelerator_pedal, DirectionRequest direction,
                      double step_size);

  const PerWheel<double>& share() const { return share_; }
  // Engine torque (N·m) at `speed` (rad/s) and pedal 0..1: drag curve + pedal*(full load - drag).
  double engine_torque(double speed, double accelerator_pedal) const;
  // Motor torque limit (N·m) at `speed` (rad/s): min(max torque, max power/speed), 0 above max speed.
  double motor_torque_limit(double speed) const;

 private:
  double driveline_speed(const PerWheel<double>& wheel_speeds) const;
  void select_gear(double driveline_speed, double accelerator_pedal, double step_size);

  PowertrainParameters parameters_;
  PerWheel<double> share_{};
  double peak_torque_ = 0.0;         // N·m, maximum of the full-load curve
  int gear_ = 1;                     // current forward gear (1-based) in drive
  double time_since_shift_ = 1.0e9;  // s
};

}  // namespace hilemu::emulator
