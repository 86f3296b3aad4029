#pragma once
// The interface every vehicle model implements. A model advances by its own fixed step only: it has
// no notion of wall-clock time, so the same inputs always produce bit-identical outputs.

#include "emulator/vehicle_inputs.hpp"
#include "emulator/vehicle_outputs.hpp"
#include "emulator/vehicle_parameters.hpp"

namespace hilemu::emulator {

class VehicleModel {
 public:
  virtual ~VehicleModel() = default;

  // Straight-line free rolling at `initial_speed` (m/s, negative = reversing), pose and time zero.
  virtual void reset(double initial_speed) = 0;
  // Advances exactly one step of step_size() seconds; inputs are held over the step (the
  // steering-wheel angle is interpolated linearly from the previous step's value).
  virtual void step(const VehicleInputs& inputs) = 0;
  virtual const VehicleOutputs& outputs() const = 0;
  virtual double time() const = 0;
  virtual double step_size() const = 0;
  virtual ModelKind kind() const = 0;
  virtual const VehicleParameters& parameters() const = 0;
};

}  // namespace hilemu::emulator
