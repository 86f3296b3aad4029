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

// The kinematic slip, given as the slip velocities of the rim over the road and the speed they are
// divided by (docs/model.md section 4): kappa = slip_velocity_longitudinal / reference_speed (SAE,
// positive when driving), tan(alpha) = slip_velocity_lateral / reference_speed (positive produces a
// positive, leftward force). Models that can work with the velocities directly skip the division.
struct TireInput {
  double slip_velocity_longitudinal = 0.0;  // m/s, omega*R - vx_wheel
  double slip_velocity_lateral = 0.0;       // m/s, -vy_wheel
  double reference_speed = 1.0;             // m/s, > 0
  double vertical_force = 0.0;              // N, >= 0
  double friction = 1.0;                    // peak road friction coefficient mu
  // rad, the wheel's inclination to the road normal in ISO signs (positive: the top of the wheel leans to
  // the right); only the Magic Formula 5.2 / 6.1 responds to it.
  double camber = 0.0;

  // An input with the slips themselves (reference speed 1 m/s).
  static TireInput from_slip(double slip_ratio, double tan_slip_angle, double vertical_force, double friction) {
    return {slip_ratio, tan_slip_angle, 1.0, vertical_force, friction};
  }
  double slip_ratio() const { return slip_velocity_longitudinal / reference_speed; }
  double lateral_slip() const { return slip_velocity_lateral / reference_speed; }
};

struct TireForces {
  double longitudinal = 0.0;  // N, along the wheel heading
  double lateral = 0.0;       // N, to the wheel's left
  // Per direction the reference speed times the secant ratio |C*slip| / |F| (C the model's own slope
  // at zero slip for this load and road): the speed at which the carcass deflection relaxes over one
  // relaxation length. It equals the reference speed in the linear range (and at zero slip), grows as
  // the contact patch slides, and is very large (no_force_relaxation_speed) where a slip meets no
  // force (no load, no friction). See docs/model.md section 4.
  double longitudinal_relaxation_speed = 0.0;  // m/s
  double lateral_relaxation_speed = 0.0;       // m/s
};

// A tire's aligning moment as parts that a vehicle model applies to the forces its carcass transmits
// (which lag the steady ones), in the vehicle model's signs on one wheel: Mz = -t (Fy - lateral_off_trail)
// + Mzr + s Fx, positive turning the wheel to the left; with the carcass settled, the steady moment.
// Given by a tire model that has one of its own (MF 6.1: MagicFormula6Tire::evaluate_with_aligning).
// No default member values, as CarcassDeflection: a vehicle model keeps a per-stage array of these.
struct TireAligning {
  double pneumatic_trail;    // m, t
  double residual_torque;    // N m, Mzr
  double moment_arm;         // m, s: the arm of Fx
  double lateral_off_trail;  // N, the part of the steady Fy at no trail (camber thrust, SVyk)
  double aligning_moment;    // N m, the steady Mz
};

// Relaxation speed reported where the force vanishes under a non-zero slip (finite, so that products
// with zero stay zero).
inline constexpr double no_force_relaxation_speed = 1e30;

class TireModel {
 public:
  virtual ~TireModel() = default;
  virtual TireForces forces(const TireInput& input, Axle axle) const = 0;
  // Wheels in front_left, front_right, rear_left, rear_right order. Returned by value: the callee
  // builds the result in place (an output parameter would be zero-filled by every caller first).
  virtual PerWheel<TireForces> forces(const PerWheel<TireInput>& inputs) const = 0;
  // Slopes at zero slip on a mu = 1 road, N/rad and N per unit slip (used by the bicycle model and tests).
  virtual double cornering_stiffness(Axle axle, double vertical_force) const = 0;
  virtual double longitudinal_stiffness(Axle axle, double vertical_force) const = 0;
  // Slip (|kappa| or |tan alpha|) at which the force peaks on a mu = 1 road; infinity for a model
  // whose force never falls with slip (Dugoff, saturating).
  virtual double peak_slip() const { return std::numeric_limits<double>::infinity(); }
  virtual std::string_view name() const = 0;
};

// Built by name through the registry: make_tire_model() in tire_registry.hpp.

// Implements the four-wheel call with a non-virtual loop over Derived::evaluate.
template <typename Derived>
class TireModelBase : public TireModel {
 public:
  // The largest force the contact patch transmits (N, the radius of the circle the tire carcass clips
  // its transients at) with `steady` the model's steady-state forces at `input`: mu Fz, for models whose
  // force never exceeds the road's mu Fz. A model with a friction of its own (Magic Formula 5.2/6.1:
  // mu_x and mu_y fall with load and exceed mu at light loads, and combined slip and the files' shifts
  // reach past the pure-slip peak) declares its own force_limit, never below |steady|, so that the
  // carcass transmits what the model says once the deflection has settled; the two-track model calls
  // the concrete model's, inlined.
  double force_limit(const TireInput& input, const TireForces&) const { return input.friction * input.vertical_force; }
  TireForces forces(const TireInput& input, Axle axle) const final {
    return static_cast<const Derived*>(this)->evaluate(input, axle);
  }
  PerWheel<TireForces> forces(const PerWheel<TireInput>& inputs) const final {
    const Derived& self = *static_cast<const Derived*>(this);
    return {self.evaluate_on_wheel(inputs[wheel::front_left], wheel::front_left),
            self.evaluate_on_wheel(inputs[wheel::front_right], wheel::front_right),
            self.evaluate_on_wheel(inputs[wheel::rear_left], wheel::rear_left),
            self.evaluate_on_wheel(inputs[wheel::rear_right], wheel::rear_right)};
  }
  // The tire as mounted on wheel `wheel_index`: the same on every wheel of an axle unless the model
  // declares its own (a .tir file describes one side of the car: MagicFormula6Tire mirrors the other).
  TireForces evaluate_on_wheel(const TireInput& input, std::size_t wheel_index) const {
    return static_cast<const Derived*>(this)->evaluate(input, axle_of(wheel_index));
  }
};

// Base of the tire models defined by constant per-axle slip stiffnesses (Dugoff, saturating): the
// slopes at zero slip, whatever the load.
template <typename Derived>
class ConstantStiffnessTire : public TireModelBase<Derived> {
 public:
  explicit ConstantStiffnessTire(const TireParameters& parameters)
      : cornering_{parameters.cornering_stiffness_front, parameters.cornering_stiffness_rear},
        longitudinal_{parameters.longitudinal_stiffness_front, parameters.longitudinal_stiffness_rear} {}

  double cornering_stiffness(Axle axle, double) const override { return cornering_[index(axle)]; }
  double longitudinal_stiffness(Axle axle, double) const override { return longitudinal_[index(axle)]; }

 protected:
  static std::size_t index(Axle axle) { return axle == Axle::front ? 0 : 1; }
  double cornering_[2];     // N/rad, front and rear
  double longitudinal_[2];  // N per unit slip
};

}  // namespace hilemu::emulator
