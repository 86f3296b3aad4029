#pragma once
// The differential of each axle: how the torque acting on an axle is shared between its two wheels.
// Open: no torque moves between the wheels (each gets its share of the drive torque, as before).
// Limited slip (clutch pack, two-way): the clutch moves up to T_lock = preload + (TBR-1)/(TBR+1)|T_axle|
// from the faster to the slower wheel, so the slower wheel can get up to TBR times the faster one's
// torque. Locked (a spool): the two wheels turn at one speed.
// Both the stuck clutch and the spool are a constraint on the rates, not a stiff spring: the moved
// torque is the one that gives both wheels the same angular acceleration, plus a correction that
// pulls a speed difference back at a rate of half the inverse sub-step (explicit RK4 integrates it
// with any sub-step; a spring stiff enough to lock would need sub-steps of microseconds). docs/model.md
// section 8.

#include "emulator/vehicle_parameters.hpp"
#include "emulator/wheel.hpp"

namespace hilemu::emulator {

class Differentials {
 public:
  Differentials(const DifferentialParameters& parameters, double substep);

  // `torque` holds each wheel's net torque about its axle (drive share, brake, rolling resistance,
  // tire), N·m; adds what each axle's differential moves between its wheels. `drive_torque`: the drive
  // torque each wheel receives; `wheel_speed` rad/s; `inverse_inertia` 1/(kg m^2). The transfer is
  // internal: for wheels of equal inertia on an axle it leaves the axle's mean acceleration unchanged.
  void couple(const PerWheel<double>& wheel_speed, const PerWheel<double>& drive_torque,
              const PerWheel<double>& inverse_inertia, PerWheel<double>& torque) const;

  bool all_open() const { return all_open_; }

 private:
  struct Axle {
    DifferentialKind kind;
    double bias;     // (TBR - 1) / (TBR + 1)
    double preload;  // N·m
  };
  Axle axles_[2];
  double correction_rate_;  // 1/s
  bool all_open_;
};

}  // namespace hilemu::emulator
