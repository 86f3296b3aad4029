#pragma once
// One interface for the tire models (Dugoff, Magic Formula, saturating): forces in the wheel frame
// from slip, load and road friction. The two-track model calls the four-wheel overload once per RK
// stage, so the virtual dispatch costs one call per stage, not one per wheel.

#include <limits>
#include <memory>
#include <string_view>

#include "emulator/vehicle_parameters.hpp"
#include "emulator/wheel.hpp"

namespace hilemu::emulator {

struct TireInput {
  double slip_ratio = 0.0;      // kappa = (omega*R - vx_wheel)/|vx_wheel|, positive when driving
  double lateral_slip = 0.0;    // tan(alpha), positive slip produces positive (leftward) force
  double vertical_force = 0.0;  // N, >= 0
  double friction = 1.0;        // peak road friction coefficient mu
};

struct TireForces {
  double longitudinal = 0.0;  // N, along the wheel heading
  double lateral = 0.0;       // N, to the wheel's left
  // Secant ratios |C*slip| / |F| per direction, C the model's own slope at zero slip for this load
  // and road: 1 in the linear range (and at zero slip), growing as the contact patch slides, very
  // large (no_force_ratio) where a slip meets no force (no load, no friction). The carcass model
  // shortens its relaxation length by this factor (docs/model.md section 4).
  double longitudinal_ratio = 1.0;
  double lateral_ratio = 1.0;
};

// Secant ratio reported where the force vanishes under a non-zero slip (finite, so that 0 * ratio = 0).
inline constexpr double no_force_ratio = 1e30;

class TireModel {
 public:
  virtual ~TireModel() = default;
  virtual TireForces forces(const TireInput& input, Axle axle) const = 0;
  // Wheels in front_left, front_right, rear_left, rear_right order.
  virtual void forces(const PerWheel<TireInput>& inputs, PerWheel<TireForces>& outputs) const = 0;
  // Slopes at zero slip on a mu = 1 road, N/rad and N per unit slip (used by the bicycle model and tests).
  virtual double cornering_stiffness(Axle axle, double vertical_force) const = 0;
  virtual double longitudinal_stiffness(Axle axle, double vertical_force) const = 0;
  // Slip (|kappa| or |tan alpha|) at which the force peaks on a mu = 1 road; infinity for a model
  // whose force never falls with slip (Dugoff, saturating).
  virtual double peak_slip() const { return std::numeric_limits<double>::infinity(); }
  virtual std::string_view name() const = 0;
};

std::unique_ptr<TireModel> make_tire_model(const TireParameters& parameters);

// Implements the four-wheel call with a non-virtual loop over Derived::evaluate.
template <typename Derived>
class TireModelBase : public TireModel {
 public:
  TireForces forces(const TireInput& input, Axle axle) const final {
    return static_cast<const Derived*>(this)->evaluate(input, axle);
  }
  void forces(const PerWheel<TireInput>& inputs, PerWheel<TireForces>& outputs) const final {
    const Derived& self = *static_cast<const Derived*>(this);
    outputs[wheel::front_left] = self.evaluate(inputs[wheel::front_left], Axle::front);
    outputs[wheel::front_right] = self.evaluate(inputs[wheel::front_right], Axle::front);
    outputs[wheel::rear_left] = self.evaluate(inputs[wheel::rear_left], Axle::rear);
    outputs[wheel::rear_right] = self.evaluate(inputs[wheel::rear_right], Axle::rear);
  }
};

}  // namespace hilemu::emulator
