#pragma once
// An ideal anti-lock stand-in, so full-braking scenarios can be compared with seed 002's measured car
// (which has ABS) as well as run locked. It is a best-case bound, not an ABS algorithm: each wheel's
// pressure is capped where its brake torque equals `utilisation` x mu x Fz x R, using the tire load
// the model reports and the road friction the scenario set, so the wheel works just below the peak of
// its force curve. A wheel that slides all the same (its friction dropped under it: a mu jump) is
// released, as every ABS releases a wheel that locks: from a slip ratio of twice the tire's peak slip
// on that road until it is back below half of it. Under the cap alone such a wheel would stay locked
// where the tire's sliding force is below the cap's torque (a Magic Formula tire slides at about two
// thirds of its peak). The peak slip is the tire model's at mu = 1 times the wheel's road friction (the
// slip stiffness does not change with the road, so the peak's slip scales with its force); a tire
// whose force does not fall past its peak (Dugoff) is never released. It acts through the model's ESC
// pressure request (VehicleInputs::esc), like a hydraulic unit.

#include "emulator/vehicle_inputs.hpp"
#include "emulator/vehicle_outputs.hpp"
#include "emulator/vehicle_parameters.hpp"

namespace hilemu::emulator::manoeuvres {

struct AntiLockSettings {
  double utilisation = 0.95;   // fraction of the friction torque the brake may apply
  double minimum_speed = 1.0;  // m/s, below which the cap is lifted (the car holds still)
  // Production ABS layout: the rear axle gets the lower of its two wheels' caps ("select-low"), so
  // that on split mu the rear brakes add no yaw moment and keep lateral grip on the high-mu side.
  // Off: every wheel is capped on its own (individual control, the best-case stopping distance).
  bool rear_select_low = false;
};

class AntiLockBrake {
 public:
  AntiLockBrake(const VehicleParameters& parameters, const AntiLockSettings& settings = {});
  // The ESC request for the next step, given the driver's master pressure (Pa).
  EscRequest update(double master_cylinder_pressure, const VehicleOutputs& outputs, const RoadConditions& road);

 private:
  AntiLockSettings settings_;
  PerWheel<double> torque_per_pressure_{};  // N·m/Pa
  double radius_ = 0.0;
  double max_pressure_ = 0.0;
  double peak_slip_ = 0.0;     // the tire's at mu = 1; infinite: its force does not fall past the peak
  PerWheel<bool> released_{};  // a wheel let go until its slip recovers
};

}  // namespace hilemu::emulator::manoeuvres
